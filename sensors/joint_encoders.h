#pragma once

/// @file
/// Joint encoders: positions quantized to encoder counts on the joint side and velocities from
/// finite differences of the quantized positions, sampled at a fixed rate.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"

namespace ipsim::sensors {

/// Joint-side encoder resolution of the 7-DoF Barrett WAM, counts per joint revolution: the
/// motor encoders have 4096 counts per motor revolution (Barrett WAM User Manual; libbarrett's
/// puck "CTS" property) times the motor-to-joint transmission ratios N1..N7 = 42, 28.25, 28.25,
/// 18, 9.48, 9.48, 14.93 (WAM User Manual, kinematics section; check the lab arm's calibration
/// file). Joints 2-3 and 5-6 are driven through differentials; each joint is taken here with its
/// own ratio, ignoring the coupling, which changes the effective resolution by a factor of order
/// one only.
std::vector<double> WamJointCountsPerRevolution();

/// Parameters of JointEncoders.
struct JointEncoderOptions {
  /// Counts per joint revolution, one per joint (> 0 each). For a prismatic joint, counts per
  /// metre times 2 pi makes the same code quantize metres.
  std::vector<double> counts_per_revolution = WamJointCountsPerRevolution();
  /// Samples per second (the WAM's pucks are read at its 500 Hz control rate).
  double sample_rate_hz = 500.0;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("counts_per_revolution", &counts_per_revolution)
                 .Positive()
                 .Doc("Joint-side counts per revolution, one per arm joint (default: the WAM's "
                      "4096 motor counts "
                      "times each joint's gear ratio)."));
    a->Visit(Field("sample_rate", &sample_rate_hz)
                 .Unit("Hz")
                 .Positive()
                 .Doc("Samples per second; readings are held in between."));
  }
};

/// One sample of all encoders.
struct JointEncoderReading {
  double time = 0.0;                 ///< The sample time k / rate, seconds.
  std::int64_t sample = -1;          ///< The sample index k.
  std::vector<std::int64_t> counts;  ///< Nearest count per joint.
  Eigen::VectorXd position;          ///< counts * 2 pi / counts_per_revolution, radians.
  /// (position_k - position_j) / ((k - j) period) against the previous sample j; zero on the
  /// first sample, where velocity_valid is false.
  Eigen::VectorXd velocity;
  bool velocity_valid = false;
};

/// The quantized joint positions: each q_i rounded to the nearest multiple of 2 pi / cpr_i, so
/// the error is at most half a count (the reading reports the centre of the count). Throws
/// std::invalid_argument if the sizes differ or a q_i is not finite.
Eigen::VectorXd QuantizeJointPositions(const Eigen::VectorXd& q,
                                       const std::vector<double>& counts_per_revolution);

/// Encoders of all joints of an arm, with sample-and-hold.
///
/// Sample k (time k / rate) is made from the first query in [k / rate, (k + 1) / rate); later
/// queries in the same period return it unchanged. Velocities are finite differences between
/// consecutive samples, as the arm's controller computes them, so a joint moving by less than a
/// count per period reads zero velocity most of the time and one count per period sometimes.
class JointEncoders {
 public:
  /// Throws std::invalid_argument if a resolution or the rate is not positive.
  explicit JointEncoders(const JointEncoderOptions& options = {});

  /// The reading at `time` for the true joint positions `q` (radians, one per joint). Throws
  /// std::invalid_argument if q has the wrong size, a q_i or the time is not finite.
  JointEncoderReading Read(const Eigen::VectorXd& q, double time);

  /// The index of the sample that covers `time`.
  std::int64_t SampleIndex(double time) const;

  const JointEncoderOptions& options() const { return options_; }

 private:
  JointEncoderOptions options_;
  JointEncoderReading held_;  // The last sample, valid once have_held_.
  bool have_held_ = false;
};

}  // namespace ipsim::sensors
