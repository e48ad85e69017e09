#include "sensors/joint_encoders.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ipsim::sensors {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
// As in the F/T sensor: keeps times meant as k * period in sample k despite rounding.
constexpr double kSampleTimeTolerance = 1e-6;

std::vector<std::int64_t> Counts(const Eigen::VectorXd& q, const std::vector<double>& cpr) {
  if (static_cast<size_t>(q.size()) != cpr.size()) {
    throw std::invalid_argument("joint encoders: " + std::to_string(q.size()) +
                                " joint positions for " + std::to_string(cpr.size()) + " encoders");
  }
  std::vector<std::int64_t> counts(cpr.size());
  for (size_t i = 0; i < cpr.size(); ++i) {
    if (!std::isfinite(q[i])) {
      throw std::invalid_argument("joint encoders: joint " + std::to_string(i) +
                                  " position is not finite");
    }
    counts[i] = std::llround(q[i] * cpr[i] / kTwoPi);
  }
  return counts;
}

Eigen::VectorXd Positions(const std::vector<std::int64_t>& counts, const std::vector<double>& cpr) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(counts.size()));
  for (size_t i = 0; i < counts.size(); ++i) {
    q[i] = static_cast<double>(counts[i]) * kTwoPi / cpr[i];
  }
  return q;
}

}  // namespace

std::vector<double> WamJointCountsPerRevolution() {
  constexpr double kMotorCounts = 4096.0;
  const double gear_ratios[7] = {42.0, 28.25, 28.25, 18.0, 9.48, 9.48, 14.93};
  std::vector<double> cpr;
  for (double n : gear_ratios) cpr.push_back(kMotorCounts * n);
  return cpr;
}

Eigen::VectorXd QuantizeJointPositions(const Eigen::VectorXd& q,
                                       const std::vector<double>& counts_per_revolution) {
  for (double c : counts_per_revolution) {
    if (!(c > 0.0)) throw std::invalid_argument("joint encoders: counts_per_revolution <= 0");
  }
  return Positions(Counts(q, counts_per_revolution), counts_per_revolution);
}

JointEncoders::JointEncoders(const JointEncoderOptions& options) : options_(options) {
  if (const std::string error = common::ValidateFields(options); !error.empty())
    throw std::invalid_argument("JointEncoderOptions: " + error);
}

std::int64_t JointEncoders::SampleIndex(double time) const {
  return static_cast<std::int64_t>(
      std::floor(time * options_.sample_rate_hz + kSampleTimeTolerance));
}

JointEncoderReading JointEncoders::Read(const Eigen::VectorXd& q, double time) {
  if (!std::isfinite(time)) throw std::invalid_argument("JointEncoders::Read: time not finite");
  const std::int64_t k = SampleIndex(time);
  if (have_held_ && held_.sample == k) return held_;

  JointEncoderReading r;
  r.sample = k;
  r.time = static_cast<double>(k) / options_.sample_rate_hz;
  r.counts = Counts(q, options_.counts_per_revolution);
  r.position = Positions(r.counts, options_.counts_per_revolution);
  r.velocity = Eigen::VectorXd::Zero(r.position.size());
  if (have_held_) {
    // Differences of integer counts first, so that the velocity is exact in counts per period.
    const double dt = static_cast<double>(k - held_.sample) / options_.sample_rate_hz;
    for (Eigen::Index i = 0; i < r.position.size(); ++i) {
      const double dcounts = static_cast<double>(r.counts[i] - held_.counts[i]);
      r.velocity[i] = dcounts * kTwoPi / options_.counts_per_revolution[i] / dt;
    }
    r.velocity_valid = true;
  }
  held_ = r;
  have_held_ = true;
  return r;
}

}  // namespace ipsim::sensors
