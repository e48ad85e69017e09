#pragma once

/// @file
/// `ipsim select`: the selector (Algorithm 1) on the belief a scenario's demonstration gives, and
/// the files it writes: selection.json (a*, its expected Δq and spread, the batches), actions.csv
/// (every action, its parameters, feasibility and per-model Δq).

#include <functional>
#include <optional>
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
  /// Per action, what its closed hand holds on the true object ("handle", "edge", "surface",
  /// "environment", "none"; see GraspTypes()), from the scenario's ground truth, which the
  /// selector never sees.
  std::vector<std::string> grasp_types;
  /// The true configuration of each object joint the selection acted on.
  std::vector<double> q_true;
};

/// What a closed hand holds on `object` with its links at `X_WL`, from where it touches it
/// (`contacts`, e.g. from world::ContactsAlong()): "handle" where it touches a cylinder of a
/// moving link; else "edge" where it touches a moving link's box within 2.5 cm of two of its
/// faces; else "surface" where it touches a moving link's box or mesh elsewhere; else
/// "environment" where it touches only the root link; "none" where it touches nothing.
std::string GraspType(const world::ArticulatedObject& object, const std::vector<common::Pose>& X_WL,
                      const std::vector<world::HandObjectContact>& contacts);

/// GraspType() of every action of `selection`, from what its hand touches on `object` (at its
/// joints' q0) in the fixed-step hand-object world of `settings` while it closes and over the
/// first quarter of the move (robot::PlanRollout with `timing`), every 20 ms: a hook meets its
/// bar or edge only once the move pulls. On `threads` threads.
std::vector<std::string> GraspTypes(const world::ArticulatedObject& object,
                                    const world::SoftHandDescription& hand,
                                    const selector::Selection& selection,
                                    const robot::ActionTiming& timing,
                                    const world::SimulationSettings& settings, int threads);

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
/// `selection_seed`, or from the scenario's seed where it is absent (the demonstration always
/// runs on the scenario's seed, so one estimate can be searched with several selection seeds, as
/// `ipsim bench select` does). Throws std::invalid_argument for a scenario without a robot action
/// or camera, or whose demonstration is infeasible.
SelectResult SelectFromScenario(const Scenario& scenario, const selector::SelectorOptions& options,
                                const std::function<void(const std::string&)>& progress,
                                std::optional<std::uint64_t> selection_seed = std::nullopt);

/// a* executed by the whole robot (arm, hand, wrist) in the scenario's true world.
/// How many of a selection's best actions ExecuteSelected() also simulates on the true object.
inline constexpr std::size_t kTopOnTrueObject = 10;

struct SelectedExecution {
  /// robot::ExecutionResult's ("ok", "infeasible", "failed"), or "not_executed" for a selection
  /// that acted where the demonstration left the part (the robot's start is not known there).
  std::string status;
  std::string message;             ///< Why not ok.
  double predicted_delta_q = 0.0;  ///< a*'s expected Δq over the models.
  /// The true joint's motion, signed along the believed move's direction (m or rad).
  double achieved_delta_q = 0.0;
  double q_start = 0.0, q_end = 0.0;  ///< The true joint's configuration, before and after.
  /// simulate(a*, o) of the selector on the true object (its reduced world, without the arm).
  std::string true_model_status;
  double true_model_delta_q = 0.0;
  std::string true_model_message;  ///< Why it was not simulated or stopped early; empty otherwise.
  /// The same with the reach from the pre-grasp pose, which the robot makes and the models skip.
  std::string true_model_with_reach_status;
  double true_model_with_reach_delta_q = 0.0;
  /// That run (with the reach) recorded (world::HandSimulationResult::series).
  world::TimeSeries true_model_series;
  /// The selection's best actions (by expected Δq, at most kTopOnTrueObject) simulated the same
  /// way on the true object, best first: whether the models' ranking holds on the truth.
  struct TrueModelOutcome {
    int action = 0;  ///< Index into Selection::actions.
    std::string status;
    double delta_q = 0.0;
    std::string message;  ///< Why it was not simulated or stopped early; empty otherwise.
  };
  std::vector<TrueModelOutcome> top_on_true_model;
  /// The robot's run: ExecuteAction()'s columns plus the object's ground truth (q_, qdot_,
  /// friction_, mode_ per joint) and the hand frame's position (hand_x, _y, _z).
  world::TimeSeries series;
};

/// Executes a* of `result` on the robot of `scenario` (robot::SimBackend, no camera) from the
/// scenario's initial state, which is where a selection from the first observation acts, the hand
/// following the believed joint as in the models. Unset when nothing was selected.
std::optional<SelectedExecution> ExecuteSelected(const Scenario& scenario,
                                                 const SelectResult& result);

/// The selector's options a scenario's `select` section asks for (threads: 2).
selector::SelectorOptions SelectorOptionsFrom(const SelectSettings& settings);

/// What a scenario run with a `select` section adds to its summary.json: selection.json's content
/// without the wall times, so that the same build gives the same digest on any machine.
nlohmann::json SelectionDigest(const SelectResult& result,
                               const std::optional<SelectedExecution>& execution);

/// selection.json's content, with a*'s execution ("execution") when given.
nlohmann::json SelectionJson(const SelectResult& result,
                             const std::optional<SelectedExecution>& execution = std::nullopt);

/// Writes `out_dir` (replacing it): selection.json, actions.csv, report.html (the batches' plot and
/// a* marked on the camera's last frame, best_on_camera.png, and on the meshes,
/// best_on_meshes.png) and, with an execution,
/// execution.csv (the robot's run) and true_model.csv (the reduced world's run of a* on the true
/// object).
void WriteSelection(const SelectResult& result, const std::string& out_dir,
                    const std::optional<SelectedExecution>& execution = std::nullopt);

}  // namespace ipsim::app
