#pragma once

/// @file
/// `ipsim bench variations`: the estimator on scenarios a new user would bring. A seeded sample of
/// variations of the shipped estimate scenarios (camera distance, azimuth and elevation,
/// resolution, the object's yaw and height, the mechanism's width and handle size, the door's
/// hinge side, the room's lighting), each run live and compared with its ground truth.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/scenario.h"

namespace ipsim::app {

/// How one variation departs from its shipped scenario.
struct Variation {
  std::string base;                    ///< "drawer_estimate", "door_estimate" or "cabinet_demo".
  double camera_distance = 1.5;        ///< From the watched part, metres.
  double camera_azimuth_deg = 0.0;     ///< About the vertical, from the object's front normal.
  double camera_elevation_deg = 30.0;  ///< Above the horizontal.
  bool qvga = false;                   ///< 320 x 240 instead of 640 x 480.
  double object_yaw_deg = 0.0;         ///< The whole scene turned about the object's origin.
  double width_scale = 1.0;     ///< The mechanism's width (its links' extent across the front).
  double handle_scale = 1.0;    ///< The handle's length and posts' spacing.
  bool hinge_mirrored = false;  ///< Door: hinged on the other side.
  double object_raise_m = 0.0;  ///< The object (and what holds it) raised, the robot's base not.
  /// The room's light (sensors::Lighting): ambient and directional intensity, and the angle of
  /// the light's direction from the camera's optical axis and its turn about it.
  double light_ambient = 0.35;
  double light_diffuse = 0.65;
  double light_off_axis_deg = 40.0;
  double light_turn_deg = 63.0;
};

/// `count` variations drawn from `seed`, cycling through the three shipped scenarios.
std::vector<Variation> SampleVariations(int count, std::uint64_t seed);

/// `base` (the shipped scenario named by variation.base, loaded) turned into the variation: the
/// object's links rescaled and mirrored in its own frame, the robot, the grasp and the scripted
/// interactions moved with it, the camera placed to look at the watched part. Throws
/// std::invalid_argument for a variation the scenario cannot take (a width or mirror for an
/// object loaded from URDF).
Scenario ApplyVariation(const Scenario& base, const Variation& variation);

/// The estimate of one variation.
struct VariationOutcome {
  int index = 0;  ///< Into the sample.
  Variation variation;
  /// "ok"; "infeasible" when the robot could not execute its action from any of the base poses
  /// tried (such a variation is reported but not scored); "failed" when the episode failed.
  std::string status;
  int base_moves = 0;     ///< Robot base poses tried beyond the scenario's own.
  bool recorded = false;  ///< Its frames were read from VariationBenchOptions::recording_dir.
  /// Per movable joint, EstimateResult::evaluation's entry, with its moving link's
  /// "shape_mean_distance_m" and "shape_coverage" where the link has a mesh.
  nlohmann::json evaluation;
};

/// The whole benchmark.
struct VariationBenchmark {
  std::vector<VariationOutcome> outcomes;
  int scored = 0;  ///< Joints of feasible variations.
  double correct_fraction = 0.0;
  double median_axis_error_deg = 0.0;
  double max_axis_error_deg = 0.0;
  double max_point_error_m = 0.0;  ///< Revolute joints' hinge lines.
  double max_q_error_fraction = 0.0;
  /// Joints that meet every target at once: the right type, the axis within 2 degrees, a hinge
  /// line within 1 cm, the final configuration within 5 % of the travel.
  double meets_targets_fraction = 0.0;
  /// The moving links' meshes (EstimateResult::link_evaluation of each scored joint's child):
  /// the median coverage and the largest mean distance over the joints whose link has a mesh,
  /// and how many scored joints' links have none.
  double median_shape_coverage = 0.0;
  double max_shape_mean_distance_m = 0.0;
  int shapes_missing = 0;
};

/// How BenchVariations runs.
struct VariationBenchOptions {
  int count = 42;          ///< Variations, cycling through the three shipped scenarios.
  std::uint64_t seed = 1;  ///< Of the sample.
  /// If set, gets a line per variation.
  std::function<void(const std::string&)> progress;
  /// If not empty, each variation's resolved scenario (with the robot base that could reach) is
  /// written there as variation_<i>.yaml, so that `ipsim estimate` repeats it.
  std::string scenario_dir;
  /// If not empty, each episode's recorded frames are kept there (a file per episode, named by
  /// a hash of everything but the estimator's options) and read back instead of simulated and
  /// rendered again: estimator options compare on the same frames at the estimator's own speed.
  std::string recording_dir;
  /// If not empty, only the variations of these indices (into the sample of `count`) run.
  std::vector<int> only;
  /// If set, changes every variation before it runs (e.g. an estimator option to compare).
  std::function<void(Scenario*)> adjust;
};

/// Runs the variations of `options`, one after the other.
VariationBenchmark BenchVariations(const VariationBenchOptions& options);

/// {"benchmark": "variations", "correct_fraction": ..., "variations": [...]}.
nlohmann::json ToJson(const VariationBenchmark& bench);

/// The benchmark as a text table, a row per scored joint (a variation that was not scored gets
/// one row with its status): the variation's camera and object, the true and the estimated type,
/// the axis, hinge-line and configuration errors, and whether every target is met; then the
/// summary line.
std::string ToTable(const VariationBenchmark& bench);

}  // namespace ipsim::app
