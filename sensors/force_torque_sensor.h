#pragma once

/// @file
/// A model of a six-axis wrist force-torque sensor (ATI Gamma, SI-130-10 calibration): constant
/// zero offset, Gaussian noise, quantization to counts, per-channel saturation, tare and a fixed
/// sample rate with sample-and-hold.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"

namespace ipsim::sensors {

/// Parameters of ForceTorqueSensor; their bounds are those of Serialize(). The defaults are an ATI
/// Gamma with the SI-130-10 calibration (ATI Industrial Automation, F/T sensor data sheet "Gamma"):
/// sensing ranges Fx, Fy +-130 N, Fz +-400 N, Tx, Ty, Tz +-10 N m; resolution 1/40 N and 1/800 N m.
struct ForceTorqueSensorOptions {
  Eigen::Vector3d force_range_N{130.0, 130.0, 400.0};  ///< Saturation at +-range, per axis.
  Eigen::Vector3d torque_range_Nm{10.0, 10.0, 10.0};   ///< Saturation at +-range, per axis.
  double force_resolution_N = 1.0 / 40.0;              ///< One count of a force channel.
  double torque_resolution_Nm = 1.0 / 800.0;           ///< One count of a torque channel.

  /// Standard deviation of the white noise per sample: two counts. ATI rates the resolution as
  /// the smallest change that the (noisy) signal resolves, so the noise is a few counts.
  double force_noise_std_N = 2.0 / 40.0;
  double torque_noise_std_Nm = 2.0 / 800.0;

  /// The constant zero offset of the gauges: `bias_force_N` plus a draw of standard deviation
  /// `bias_force_std_N` per axis, made once from the seed (likewise for torque). Strain-gauge
  /// offsets drift by a few percent of the range between power-ups, which is why the real sensor
  /// is tared before each interaction.
  Eigen::Vector3d bias_force_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_torque_Nm = Eigen::Vector3d::Zero();
  double bias_force_std_N = 1.0;
  double bias_torque_std_Nm = 0.05;

  /// Samples per second; readings change only at multiples of 1 / sample_rate_hz. 500 Hz is the
  /// WAM's control rate, at which the lab reads the sensor.
  double sample_rate_hz = 500.0;

  /// Root seed of the sensor's stream (a scenario's RandomStream::kForceTorque): the bias uses
  /// DeriveSeed(seed, 0) and sample k uses DeriveSeed(DeriveSeed(seed, 1), k), so a sample's noise
  /// does not depend on how often or in which order the sensor is queried.
  std::uint64_t seed = 0;

  /// Declares every field but `seed` once (scenarios derive the seed from their own).
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("force_range", &force_range_N)
                 .Unit("N")
                 .Positive()
                 .Doc("Saturation at +-range of the force channels Fx, Fy, Fz."));
    a->Visit(Field("torque_range", &torque_range_Nm)
                 .Unit("N m")
                 .Positive()
                 .Doc("Saturation at +-range of the torque channels Tx, Ty, Tz."));
    a->Visit(Field("force_resolution", &force_resolution_N)
                 .Unit("N")
                 .Positive()
                 .Doc("One count of a force channel."));
    a->Visit(Field("torque_resolution", &torque_resolution_Nm)
                 .Unit("N m")
                 .Positive()
                 .Doc("One count of a torque channel."));
    a->Visit(Field("force_noise_std", &force_noise_std_N)
                 .Unit("N")
                 .NonNegative()
                 .Doc("Standard deviation of the white noise of a force sample (two counts)."));
    a->Visit(Field("torque_noise_std", &torque_noise_std_Nm)
                 .Unit("N m")
                 .NonNegative()
                 .Doc("Standard deviation of the white noise of a torque sample (two counts)."));
    a->Visit(Field("bias_force", &bias_force_N)
                 .Unit("N")
                 .Finite()
                 .Doc("Mean zero offset of the force gauges, per axis."));
    a->Visit(Field("bias_torque", &bias_torque_Nm)
                 .Unit("N m")
                 .Finite()
                 .Doc("Mean zero offset of the torque gauges, per axis."));
    a->Visit(Field("bias_force_std", &bias_force_std_N)
                 .Unit("N")
                 .NonNegative()
                 .Doc("Standard deviation of the force offset drawn once per run (drift between "
                      "power-ups)."));
    a->Visit(Field("bias_torque_std", &bias_torque_std_Nm)
                 .Unit("N m")
                 .NonNegative()
                 .Doc("Standard deviation of the torque offset drawn once per run."));
    a->Visit(Field("sample_rate", &sample_rate_hz)
                 .Unit("Hz")
                 .Positive()
                 .Doc("Samples per second; readings are held in between."));
  }
};

/// One sample of the sensor, in the sensor frame.
struct ForceTorqueReading {
  double time = 0.0;                                    ///< The sample time k / rate, seconds.
  std::int64_t sample = -1;                             ///< The sample index k.
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();    ///< After tare; zero when invalid.
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();  ///< After tare; zero when invalid.
  /// Channels Fx, Fy, Fz, Tx, Ty, Tz whose gauges were at the end of their range; the value of a
  /// saturated channel is the range, not the load.
  std::array<bool, 6> saturated{};
  /// False when the true wrench (or the time) was not finite: force and torque are then zero
  /// and must not be used.
  bool valid = false;

  /// Whether any channel saturated.
  bool AnySaturated() const;
};

/// A wrist force-torque sensor with sample-and-hold.
///
/// Sample k (time k / rate) is made from the first query whose time falls in [k / rate,
/// (k + 1) / rate): raw = true + bias + noise, clamped at +-range (flagging the channel), rounded
/// to the resolution (counts), minus the tare offset. Later queries in the same period return
/// that sample unchanged, whatever wrench they pass: query at least once per period for the
/// readings to follow the load. Saturation is judged on the raw gauge value, before the tare,
/// as on the real transducer.
class ForceTorqueSensor {
 public:
  /// Throws std::invalid_argument if a range, resolution or the rate is not positive or a noise
  /// or bias standard deviation is negative.
  explicit ForceTorqueSensor(const ForceTorqueSensorOptions& options = {});

  /// The reading at `time` (seconds, >= 0 expected) for the true wrench (`force_N`, `torque_Nm`)
  /// on the sensor, in the sensor frame. A non-finite wrench or time gives an invalid reading.
  ForceTorqueReading Read(const Eigen::Vector3d& force_N, const Eigen::Vector3d& torque_Nm,
                          double time);

  /// Tares the sensor like the real one's bias command: the mean of `readings` (readings this
  /// sensor returned since the last tare, typically N consecutive samples with the hand at rest) is
  /// subtracted from all later readings, on top of any earlier tare. Invalid and saturated readings
  /// are skipped, since they say nothing about the offset. The offset is not rounded to counts
  /// (ATI's software subtracts the averaged bias in floating point). Throws std::invalid_argument
  /// if no usable reading is left.
  void Tare(const std::vector<ForceTorqueReading>& readings);

  /// Forgets the tare offset.
  void ClearTare();

  /// The constant zero offset of the gauges (drawn at construction): force then torque.
  const Eigen::Vector3d& bias_force_N() const { return bias_force_N_; }
  const Eigen::Vector3d& bias_torque_Nm() const { return bias_torque_Nm_; }

  /// The index of the sample that covers `time`.
  std::int64_t SampleIndex(double time) const;

  const ForceTorqueSensorOptions& options() const { return options_; }

 private:
  ForceTorqueReading Sample(const Eigen::Vector3d& force_N, const Eigen::Vector3d& torque_Nm,
                            std::int64_t k) const;

  ForceTorqueSensorOptions options_;
  Eigen::Vector3d bias_force_N_;
  Eigen::Vector3d bias_torque_Nm_;
  Eigen::Vector3d tare_force_N_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tare_torque_Nm_ = Eigen::Vector3d::Zero();
  ForceTorqueReading held_;  // The last sample, untared; valid once have_held_.
  bool have_held_ = false;
};

}  // namespace ipsim::sensors
