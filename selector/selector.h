#pragma once

/// @file
/// Algorithm 1 of the paper: the action that maximizes the expected joint motion E[Δq(a)] over
/// models sampled from the belief, each action's Δq predicted by simulating it in the reduced
/// hand-object world, batches proposed by one of the three samplers.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "estimator/belief.h"
#include "robot/action.h"
#include "selector/action_space.h"
#include "selector/reachability.h"
#include "selector/samplers.h"
#include "world/hand_object_simulation.h"
#include "world/soft_hand.h"

namespace ipsim::selector {

/// Parameters of SelectAction().
struct SelectorOptions {
  int models = 3;        ///< N_model: models sampled from the belief.
  int batches = 10;      ///< N_batches.
  int batch_size = 100;  ///< N_batchsize.
  SamplerKind sampler = SamplerKind::kBayesianOptimization;
  SamplerOptions sampling;
  ActionSpaceOptions space;
  /// The reduced world's phases (it starts at the grasp pose: no reach, no hold); the robot's
  /// reach check plans with `reach_timing`.
  robot::ActionTiming timing;
  robot::ActionTiming reach_timing;
  /// The meshes of sampled models are coarsened to this cell (metres) before simulation and
  /// before the action space is built on them.
  double mesh_cell = 0.008;
  /// The reduced world's integration (fixed 1-ms implicit-Euler steps by default) and when an
  /// outcome counts as decided.
  world::SimulationSettings simulation;
  world::ActionDecisionOptions decision;
  int threads = 2;
  /// Where the part starts: false, where the belief last saw it (the demonstration's end); true,
  /// where it first saw it (the part put back before the action: the belief's configuration 0),
  /// so that the move drives it across the whole observed range the other way.
  bool from_first_observation = false;
  /// Replaces the belief's friction of the joint acted on (what a user knows or assumes about
  /// the mechanism's dynamics); unset, the belief's own Gaussians.
  std::optional<estimator::FrictionGaussian> stiction, kinetic;
  /// Infeasible proposals are moved to the nearest reachable parameters found by this many draws
  /// at each of a few growing radii (0: never repaired, only dropped).
  int repair_draws = 4;

  SelectorOptions();
};

/// How constrain(a) treated a proposal.
enum class Feasibility { kFeasible, kRepaired, kDropped };
/// "feasible", "repaired", "dropped".
const char* ToString(Feasibility feasibility);

/// One evaluated action.
struct EvaluatedAction {
  int batch = 0;
  int index = 0;          ///< In the batch.
  ActionVector proposed;  ///< As the sampler proposed it.
  ActionVector x;         ///< After constrain(a).
  SurfacePoint surface;   ///< Where x grasps the moving link's mesh.
  robot::Action action;   ///< The grasp x stands for.
  Feasibility feasibility = Feasibility::kFeasible;
  /// Why it was repaired or dropped, or the first model's note on its simulation (a hand that
  /// starts inside the object, a diverged step); empty otherwise.
  std::string reason;
  /// Per model: the outcome (absent when dropped, or where the model's joint is not movable).
  std::vector<std::optional<world::ActionOutcome>> outcomes;
  std::vector<double> delta_q;    ///< Per model, signed towards the move's goal (0 where none).
  double expected_delta_q = 0.0;  ///< The objective: the mean over the models (0 when dropped).
  double delta_q_std = 0.0;       ///< The spread over the models.
};

/// Per batch, over every action evaluated up to and including it.
struct BatchSummary {
  double best = 0.0;
  double top100_mean = 0.0;  ///< The mean objective of the best 100 actions so far.
  double tenth_best = 0.0;
  int feasible = 0, repaired = 0, dropped = 0;  ///< In this batch.
  double seconds = 0.0;                         ///< Wall time of the batch.
  /// Of which: the sampler's proposals, constrain(a) and simulate(a, o) on the models.
  double propose_seconds = 0.0, constrain_seconds = 0.0, simulate_seconds = 0.0;
};

/// The outcome of SelectAction().
struct Selection {
  std::vector<EvaluatedAction> actions;  ///< In evaluation order.
  std::vector<BatchSummary> batches;
  int best = -1;             ///< Index into actions of a*, -1 if none moved.
  common::JointModel joint;  ///< The believed joint the moves follow.
  /// The models' goal joint configuration and kinds, per model ("prismatic", "rigid", ...).
  std::vector<std::string> model_joint_types;
  std::string message;  ///< Why nothing could be selected; empty otherwise.
};

/// Runs Algorithm 1 on `belief`'s first joint (the one the robot interacted with): samples
/// options.models objects from the belief (estimator::SampleObject, stream DeriveSeed(seed, m)),
/// builds the action space on the moving link's mesh, then per batch proposes actions
/// (DeriveSeed(seed, batch) roots the sampler's streams), constrains them (the open hand fits
/// at the grasp in some model, FitHand() turning it where it does not, and the arm reaches the
/// whole action: `reach`; unset, no arm to check) and simulates each on every model on
/// options.threads threads. The result is the same for every thread count. `progress`, if set,
/// receives a line per batch. Returns a Selection with a message instead of throwing when the
/// belief has no movable joint or no mesh for its moving link.
Selection SelectAction(const estimator::Belief& belief, const std::optional<ArmReach>& reach,
                       const world::SoftHandDescription& hand, const SelectorOptions& options,
                       std::uint64_t seed,
                       const std::function<void(const std::string&)>& progress = nullptr);

}  // namespace ipsim::selector
