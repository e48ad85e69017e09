#pragma once

/// @file
/// `ipsim select`: the selector (Algorithm 1) on the belief a scenario's demonstration gives, and
/// the files it writes: selection.json (a*, its expected Δq and spread, the batches), actions.csv
/// (every action, its parameters, feasibility and per-model Δq).

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/estimate.h"
#include "app/scenario.h"
#include "selector/selector.h"

namespace ipsim::app {

/// The selection on one scenario, with what the estimate that fed it found.
struct SelectResult {
  std::string scenario;
  EstimateResult estimate;
  selector::Selection selection;
  selector::SelectorOptions options;
  /// Per action, what it grasps on the true object ("handle", "edge", "surface", "environment",
  /// "none"), from the scenario's ground truth, which the selector never sees.
  std::vector<std::string> grasp_types;
};

/// What a point grasps on `object` with its links at `X_WL`: "handle" where the nearest shape
/// within 3 cm is a cylinder, "edge" where it is a box and the point lies within 2.5 cm of two of
/// its faces, "surface" on a box elsewhere, "environment" on the root link's shapes, "none" with
/// nothing within 3 cm.
std::string GraspType(const world::ArticulatedObject& object, const std::vector<common::Pose>& X_WL,
                      const Eigen::Vector3d& p_W);

/// The robot of `scenario` as constrain(a) checks it: its arm, base and hand mount, starting from
/// its initial configuration, the inverse kinematics of its execution options with few restarts.
/// Throws std::invalid_argument for a scenario without a robot action.
selector::ArmReach ScenarioReach(const Scenario& scenario);

/// The selector on the belief of `estimate` (an estimate of `scenario`'s demonstration), with the
/// scenario's robot checking reach, its streams rooted at `seed`.
SelectResult SelectOnEstimate(const Scenario& scenario, const EstimateResult& estimate,
                              const selector::SelectorOptions& options, std::uint64_t seed,
                              const std::function<void(const std::string&)>& progress);

/// Runs the scenario's demonstration through the estimator, then SelectOnEstimate() seeded from
/// the scenario's seed. Throws std::invalid_argument for a scenario without a robot action or
/// camera, or whose demonstration is infeasible.
SelectResult SelectFromScenario(const Scenario& scenario, const selector::SelectorOptions& options,
                                const std::function<void(const std::string&)>& progress);

/// selection.json's content.
nlohmann::json SelectionJson(const SelectResult& result);

/// Writes `out_dir` (replacing it): selection.json and actions.csv.
void WriteSelection(const SelectResult& result, const std::string& out_dir);

}  // namespace ipsim::app
