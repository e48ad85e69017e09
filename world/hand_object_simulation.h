#pragma once

/// @file
/// The reduced world the selector simulates actions in: the soft hand, driven at the wrist, and
/// the articulated object. The arm's kinematic feasibility is checked separately, as in the paper.
/// SimulateHandOnObject() records a whole run; SimulateAction() answers the selector's question
/// (how far does this action move the joint?) and stops as soon as the answer is known.

#include <string>
#include <vector>

#include "world/articulated_object.h"
#include "world/hand_object_stepper.h"
#include "world/simulation.h"
#include "world/soft_hand.h"
#include "world/time_series.h"

namespace ipsim::world {

/// The outcome of SimulateHandOnObject().
struct HandSimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;
  double end_time = 0.0;
  /// Columns: t; per movable joint q_<name>, qdot_<name>, mode_<name>; palm_x, palm_y, palm_z
  /// (the hand frame's origin); wrench_fx, _fy, _fz, _tx, _ty, _tz (the wrist's wrench on the
  /// palm about the hand origin, world frame: what the wrist F/T sensor measures, up to sign and
  /// frame); pressure; contacts (number of touching hand-object pairs).
  TimeSeries series;
  std::vector<JointOutcome> joints;  ///< Movable joints in declaration order.
  long steps = 0;
  long realizations = 0;
  long events = 0;
};

/// Simulates `hand` following `command` against `object` (from rest at each joint's q0, fingers
/// straight, palm at the first commanded pose). Divergence is recorded, never thrown; invalid
/// inputs throw std::invalid_argument.
HandSimulationResult SimulateHandOnObject(const ArticulatedObject& object,
                                          const SoftHandDescription& hand,
                                          const HandCommand& command,
                                          const SimulationSettings& settings);

/// How a simulated action ended.
enum class ActionStatus {
  kMoved,       ///< The hand still held the object at the end and the goal joint moved.
  kStuck,       ///< The hand still held the object at the end but the goal joint barely moved.
  kSlippedOff,  ///< The hand touched the object after closing but had lost it by the end.
  kMissed,      ///< No contact once the hand had closed.
  kInfeasible,  ///< Not simulated: the hand starts inside the object, or the robot cannot
                ///< execute the action (the caller's verdict).
  kDiverged,    ///< The simulation diverged (see ActionOutcome::message).
};

/// "moved", "stuck", "slipped_off", "missed", "infeasible", "diverged".
const char* ToString(ActionStatus status);

/// One action for SimulateAction(): the hand's command and what the move is meant to do.
struct ActionRollout {
  HandCommand command;
  /// When the hand has closed (the end of the pressure ramp), seconds: contact is decided here.
  double closed_time = 0.0;
  /// The joint the move drives (index into ArticulatedObject::joints, a movable joint) and the
  /// configuration it drives it towards; Δq counts positive towards it.
  int goal_joint = 0;
  double q_goal = 0.0;
};

/// When SimulateAction() may stop before the command ends, and what counts as motion.
struct ActionDecisionOptions {
  /// Stop once the outcome is known: no contact when the hand has closed (missed) or contact
  /// lost (slipped off), with every joint at rest and no pose left in the command that brings
  /// the hand back to the object; the goal joint at rest at the limit it is driven to, the hand
  /// holding (moved). False runs every action to the end of its command.
  bool decide_early = true;
  /// How much closer than touching the rest of the command may bring the hand before an early
  /// miss or slip-off is refused, metres (on top of the wrist spring's current stretch).
  double return_margin = 0.01;
  /// A joint slower than this is at rest (a sticking joint is exactly at rest), rad/s or m/s.
  double rest_speed = 1e-3;
  /// The goal joint is at its limit within this fraction of its range.
  double limit_fraction = 0.01;
  /// The goal joint moved if Δq is at least this fraction of |q_goal - q0|.
  double moved_fraction = 0.02;
  /// A hand that starts deeper than this inside the object (metres) cannot have reached its
  /// grasp pose: the action is infeasible and is not simulated.
  double max_initial_penetration = 0.002;
};

/// What SimulateAction() found.
struct ActionOutcome {
  ActionStatus status = ActionStatus::kMoved;
  std::string message;  ///< Why it diverged; empty otherwise.
  /// The goal joint's signed Δq towards q_goal at the end (m or rad).
  double goal_delta_q = 0.0;
  /// Every movable joint's q(end) - q0, in declaration order (the goal joint's with the sign
  /// towards q_goal).
  std::vector<double> delta_q;
  double end_time = 0.0;       ///< When the simulation stopped, seconds.
  bool decided_early = false;  ///< Whether it stopped before the command's end.
  long steps = 0;
  long realizations = 0;
  long events = 0;  ///< Stick-slip transitions of the object's joints.
};

/// Simulates `rollout` on `object` (a model, e.g. sampled from a belief; taken by value) with
/// `hand`, every `settings.report_interval` checking whether the outcome is decided (`options`).
/// Divergence is an outcome, never thrown; invalid inputs throw std::invalid_argument.
ActionOutcome SimulateAction(ArticulatedObject object, const SoftHandDescription& hand,
                             const ActionRollout& rollout, const SimulationSettings& settings,
                             const ActionDecisionOptions& options = {});

/// What the hand touches along `rollout`: the hand-object contacts at each of `times` (seconds,
/// increasing) on the fixed-step stepper (settings.integrator.max_step, settings.gravity_W), for
/// telling what a grasp holds. The lists end early where the simulation fails.
std::vector<std::vector<HandObjectContact>> ContactsAlong(const ArticulatedObject& object,
                                                          const SoftHandDescription& hand,
                                                          const ActionRollout& rollout,
                                                          const SimulationSettings& settings,
                                                          const std::vector<double>& times);

/// SimulateAction() for every rollout on up to `threads` threads, outcomes in rollout order and
/// independent of the thread count.
std::vector<ActionOutcome> SimulateActions(const ArticulatedObject& object,
                                           const SoftHandDescription& hand,
                                           const std::vector<ActionRollout>& rollouts,
                                           const SimulationSettings& settings,
                                           const ActionDecisionOptions& options, int threads);

}  // namespace ipsim::world
