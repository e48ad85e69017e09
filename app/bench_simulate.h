#pragma once

/// @file
/// `ipsim bench simulate`: what the selector's simulate(a, o) costs on actions drawn as its
/// samplers draw them, and how far its answers are from a tight reference integration.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "robot/action.h"
#include "world/hand_object_simulation.h"

namespace ipsim::app {

/// How one object's actions were simulated at the selector's settings.
struct ActionBenchmark {
  std::string object;     ///< "drawer" or "door".
  int actions = 0;        ///< Nominal hook grasps plus sampled actions.
  int nominal_hooks = 0;  ///< Of which the nominal hook grasps.
  double median_ms_per_action = 0.0;
  double mean_ms_per_action = 0.0;
  double max_ms_per_action = 0.0;
  double simulated_seconds_per_action = 0.0;  ///< The command's duration.
  double mean_simulated_seconds = 0.0;        ///< After early decisions.
  double median_steps = 0.0;
  double median_realizations = 0.0;
  std::map<std::string, int> outcomes;  ///< Count per world::ActionStatus name.
  /// Fraction of actions whose status equals the reference's and whose Δq is within
  /// max(1 mm, 5 % of the travel) (revolute: max(0.01 rad, 5 %)) of it; -1 without a reference.
  double reference_agreement = -1.0;
  /// Actions held to the end (moved, stuck) in one and not in the other (slipped off, missed).
  int hold_mismatches = 0;
  double median_goal_delta_q = 0.0;  ///< m or rad.

  /// One action as simulated, and as the reference simulated it.
  struct Action {
    std::string status;
    double goal_delta_q = 0.0;
    double ms = 0.0;
    long realizations = 0;
    std::string reference_status;  ///< Empty without a reference.
    double reference_goal_delta_q = 0.0;
  };
  std::vector<Action> per_action;  ///< In BenchActions() order.
};

/// The bench's actions on the shipped object `object` ("drawer" or "door"): `nominal` hook grasps
/// of its handle, then `sampled` sampler-like actions drawn from a stream fixed per object (see
/// BenchSimulate()). Throws std::invalid_argument for another object.
std::vector<robot::Action> BenchActions(const std::string& object, int nominal, int sampled);

/// The selector's integrator settings: fixed implicit-Euler steps of 1 ms on the project's own
/// hand-object dynamics.
world::IntegratorSettings SelectorIntegrator();

/// The whole benchmark.
struct SimulateBenchmark {
  std::vector<ActionBenchmark> objects;
  /// Wall time of every object's batch on one thread over the same batches on two threads.
  double speedup_2_threads = 0.0;
  /// Whether the two-thread outcomes equal the one-thread outcomes bit for bit.
  bool threads_identical = false;
  std::string integrator;  ///< The selector's settings, e.g. "cpodes 0.01".
  std::string reference;   ///< The reference's, e.g. "cpodes 1e-06", or "none".
};

/// Simulates, per shipped object (drawer, door), `nominal_hooks` hook grasps of its handle (a grid
/// over the height in the hand and the position along the handle) and `sampled` actions drawn
/// with a fixed seed as a random sampler draws them: grasp points around and off the handle with
/// tilted approach directions and rolls (60 %), edge grasps of the front's edge (20 %), grasps
/// beside the front that close on nothing (10 %), and points elsewhere on the front (10 %). Each
/// action is timed on one thread at the selector's settings; then the batches run on two threads;
/// with `reference`, each action is simulated again to its end at accuracy 1e-6 on `threads`
/// threads. `selector` is the selector's integrator; the reference is always CPodes at accuracy
/// 1e-6. `progress`, if set, receives a line per object and per slow action (over a second).
SimulateBenchmark BenchSimulate(int nominal_hooks, int sampled, bool reference, int threads,
                                const std::function<void(const std::string&)>& progress = {},
                                const world::IntegratorSettings& selector = SelectorIntegrator());

/// {"benchmark": "simulate", "median_ms_per_action": ..., "objects": {name: {...}}, ...}.
nlohmann::json ToJson(const SimulateBenchmark& bench);

}  // namespace ipsim::app
