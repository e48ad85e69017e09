#pragma once

/// @file
/// `ipsim estimate-joint TRACK`: the joint-model level of the estimator alone, on the track of
/// a moving part read from a file, printed as one JSON object.

#include <optional>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "estimator/joint_model_estimator.h"

namespace ipsim::app {

/// Options of `ipsim estimate-joint`.
struct EstimateJointOptions {
  /// Standard deviation of each position coordinate (m); absent: estimated from the track by
  /// estimator::EstimateJointNoise (real tracks rarely come with a calibrated noise).
  std::optional<double> position_sigma;
  /// Standard deviation of the orientation per axis (rad), for tracks with quaternions.
  double rotation_sigma = 0.02;
  /// Seconds between samples (the files carry no times).
  double period = 1.0 / 30;
};

/// The JSON form of an estimate: `type`, `probabilities`, the parameters of the most probable
/// joint with their standard deviations at top level (`axis`, `axis_std_deg`, and for revolute
/// `point`, `point_std`, `radius`, `radius_std`; `q`, `q_std`, `range`), both joints' parameters
/// under `prismatic` and `revolute`, `entropy`, `num_measurements` and the motion seen.
nlohmann::json JointEstimateToJson(const estimator::JointEstimate& estimate);

/// Runs the joint level over the track in `path` and prints one JSON object (with the
/// `position_sigma` used) and a newline on `out`. Returns 0; or 2 with `file:line: message` (or
/// the reason the file cannot be read) on `err` and nothing on `out` when the track cannot be
/// loaded or an option is out of range.
int RunEstimateJoint(const std::string& path, const EstimateJointOptions& options,
                     std::ostream& out, std::ostream& err);

}  // namespace ipsim::app
