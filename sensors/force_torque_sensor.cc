#include "sensors/force_torque_sensor.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "common/random.h"

namespace ipsim::sensors {
namespace {

// Stream ids under the sensor's seed.
constexpr std::uint64_t kBiasStream = 0;
constexpr std::uint64_t kNoiseStream = 1;

// Times that are meant to be exact multiples of the period (k * 0.002) land a few ulps below
// them in floating point; this fraction of a period keeps them in sample k.
constexpr double kSampleTimeTolerance = 1e-6;

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("ForceTorqueSensorOptions: " + what);
}

}  // namespace

bool ForceTorqueReading::AnySaturated() const {
  for (bool s : saturated) {
    if (s) return true;
  }
  return false;
}

ForceTorqueSensor::ForceTorqueSensor(const ForceTorqueSensorOptions& options) : options_(options) {
  const std::string error = common::ValidateFields(options);
  Require(error.empty(), error);
  common::SplitMix64 rng(common::DeriveSeed(options.seed, kBiasStream));
  bias_force_N_ = options.bias_force_N;
  bias_torque_Nm_ = options.bias_torque_Nm;
  for (int i = 0; i < 3; ++i)
    bias_force_N_[i] += options.bias_force_std_N * common::StandardNormal(rng);
  for (int i = 0; i < 3; ++i) {
    bias_torque_Nm_[i] += options.bias_torque_std_Nm * common::StandardNormal(rng);
  }
}

std::int64_t ForceTorqueSensor::SampleIndex(double time) const {
  return static_cast<std::int64_t>(
      std::floor(time * options_.sample_rate_hz + kSampleTimeTolerance));
}

ForceTorqueReading ForceTorqueSensor::Sample(const Eigen::Vector3d& force_N,
                                             const Eigen::Vector3d& torque_Nm,
                                             std::int64_t k) const {
  ForceTorqueReading r;
  r.sample = k;
  r.time = static_cast<double>(k) / options_.sample_rate_hz;
  if (!force_N.allFinite() || !torque_Nm.allFinite()) return r;  // valid = false, zero wrench.

  common::SplitMix64 rng(common::DeriveSeed(common::DeriveSeed(options_.seed, kNoiseStream),
                                            static_cast<std::uint64_t>(k)));
  // One channel: load + offset + noise, clamped at the gauge range, rounded to counts.
  auto channel = [&rng](double load, double bias, double noise_std, double range, double resolution,
                        bool* saturated) {
    double raw = load + bias + noise_std * common::StandardNormal(rng);
    *saturated = std::abs(raw) >= range;
    if (*saturated) raw = std::copysign(range, raw);
    return std::round(raw / resolution) * resolution;
  };
  for (int i = 0; i < 3; ++i) {
    r.force_N[i] = channel(force_N[i], bias_force_N_[i], options_.force_noise_std_N,
                           options_.force_range_N[i], options_.force_resolution_N, &r.saturated[i]);
  }
  for (int i = 0; i < 3; ++i) {
    r.torque_Nm[i] =
        channel(torque_Nm[i], bias_torque_Nm_[i], options_.torque_noise_std_Nm,
                options_.torque_range_Nm[i], options_.torque_resolution_Nm, &r.saturated[3 + i]);
  }
  r.valid = true;
  return r;
}

ForceTorqueReading ForceTorqueSensor::Read(const Eigen::Vector3d& force_N,
                                           const Eigen::Vector3d& torque_Nm, double time) {
  if (!std::isfinite(time)) return ForceTorqueReading{};  // Invalid, no sample index.
  const std::int64_t k = SampleIndex(time);
  if (!have_held_ || held_.sample != k) {
    held_ = Sample(force_N, torque_Nm, k);
    have_held_ = true;
  }
  // The held sample is kept untared so that a tare applies to it at once.
  ForceTorqueReading r = held_;
  if (r.valid) {
    r.force_N -= tare_force_N_;
    r.torque_Nm -= tare_torque_Nm_;
  }
  return r;
}

void ForceTorqueSensor::Tare(const std::vector<ForceTorqueReading>& readings) {
  Eigen::Vector3d sum_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_torque = Eigen::Vector3d::Zero();
  int used = 0;
  for (const ForceTorqueReading& r : readings) {
    if (!r.valid || r.AnySaturated()) continue;
    sum_force += r.force_N;
    sum_torque += r.torque_Nm;
    ++used;
  }
  if (used == 0) {
    throw std::invalid_argument("ForceTorqueSensor::Tare: no valid, unsaturated reading among " +
                                std::to_string(readings.size()));
  }
  // The readings already have the current tare subtracted, so their mean adds to it.
  tare_force_N_ += sum_force / used;
  tare_torque_Nm_ += sum_torque / used;
}

void ForceTorqueSensor::ClearTare() {
  tare_force_N_.setZero();
  tare_torque_Nm_.setZero();
}

}  // namespace ipsim::sensors
