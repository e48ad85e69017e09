#pragma once

/// @file
/// The paper's action (section III-B): a grasp or push frame on the surface of the movable link
/// and an approach direction, executed in three phases: reach to a pre-grasp pose along the
/// approach vector, close the hand, move the hand along the believed direction of the mechanism's
/// DoF between the borders of the joint range observed so far.

#include <string>

#include <Eigen/Core>

#include "common/joint.h"
#include "world/articulated_object.h"
#include "world/hand_object_simulation.h"
#include "world/soft_hand.h"

namespace ipsim::robot {

/// One action a in S^2 x SE(3).
struct Action {
  /// The hand frame H at the grasp (see world::SoftHandDescription): z_H points into the surface.
  common::Pose X_WG;
  /// Direction of travel while reaching, world frame, unit; usually z_H.
  Eigen::Vector3d approach_W = Eigen::Vector3d::UnitX();
};

/// Durations and extents of the three phases.
struct ActionTiming {
  double pre_grasp_distance = 0.06;  ///< Metres back along the approach.
  /// Seconds from pre-grasp to grasp; 0 starts at the grasp pose (the selector's reduced world,
  /// where the arm's reach is checked kinematically instead).
  double reach = 0.3;
  double close = 0.3;     ///< Seconds of pressure ramp to `pressure`.
  double move = 1.2;      ///< Seconds of motion along the DoF.
  double hold = 0.1;      ///< Seconds at the end, hand still closed.
  double pressure = 1.0;  ///< Actuation pressure when closed, [0, 1].
  int move_knots = 12;    ///< Waypoints of the move (an arc for revolute joints).
  /// Seconds of each of two slow pulls before the move, with a pause between them (0: none).
  /// The first takes up the grasp's slack and moves the part off its stop; in the pause the part
  /// comes to rest, held by its stiction; in the second the load on the resting part builds up
  /// slowly enough for the wrist sensor to see the force at which it breaks away, which a pull at
  /// full speed hides in the arm's jerk (and a part leaving its stop shares with the stop).
  double take_up = 0.0;
  double take_up_pause = 0.3;    ///< Seconds between the two slow pulls.
  double take_up_speed = 0.004;  ///< Speed of the grasp in a slow pull, m/s (along the arc).

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("pre_grasp_distance", &pre_grasp_distance)
                 .Unit("m")
                 .NonNegative()
                 .Doc("Distance back along the approach where the reach starts."));
    a->Visit(Field("reach", &reach)
                 .Unit("s")
                 .NonNegative()
                 .Doc("From pre-grasp to grasp; 0 starts at the grasp pose."));
    a->Visit(Field("close", &close).Unit("s").Positive().Doc("Pressure ramp to `pressure`."));
    a->Visit(Field("move", &move).Unit("s").Positive().Doc("Motion along the DoF."));
    a->Visit(Field("hold", &hold).Unit("s").NonNegative().Doc("At the end, hand still closed."));
    a->Visit(Field("pressure", &pressure).InRange(0.0, 1.0).Doc("Actuation pressure when closed."));
    a->Visit(Field("move_knots", &move_knots)
                 .AtLeast(1)
                 .Doc("Waypoints of the move (an arc for revolute joints)."));
    a->Visit(Field("take_up", &take_up)
                 .Unit("s")
                 .NonNegative()
                 .Doc("Each of two slow pulls before the move, so that the wrist sees the "
                      "break-away force; 0: none."));
    a->Visit(Field("take_up_pause", &take_up_pause)
                 .Unit("s")
                 .NonNegative()
                 .Doc("Pause between the two slow pulls, in which the part comes to rest."));
    a->Visit(Field("take_up_speed", &take_up_speed)
                 .Unit("m/s")
                 .Positive()
                 .Doc("Speed of the grasp during the take-up (along the arc for a revolute "
                      "joint)."));
  }

  /// Total duration of the plan, seconds.
  double Duration() const {
    return reach + close + (take_up > 0.0 ? 2.0 * take_up + take_up_pause : 0.0) + move + hold;
  }
};

/// A hook grasp of a bar (a handle) of radius `bar_radius` centred at p_W_bar with its axis along
/// `bar_axis_W`, approached along `approach_W` (perpendicular to the bar): the hand's x axis lies
/// along the bar and the bar sits in front of the palm, `clearance` beyond its face and
/// `height_in_hand` along the fingers from the palm's centre (just past the finger roots), so that
/// curling fingers wrap over and behind it.
Action HookGrasp(const Eigen::Vector3d& p_W_bar, const Eigen::Vector3d& bar_axis_W,
                 const Eigen::Vector3d& approach_W, double bar_radius,
                 double height_in_hand = 0.065, double clearance = 0.013);

/// The configuration the move phase drives towards: the border of the observed range farther
/// from the current configuration.
double MoveTarget(const common::JointModel& joint);

/// The hand command that executes `action` under `belief`: the hand starts at the pre-grasp pose,
/// reaches the grasp pose, closes, then follows the motion the believed joint would give the
/// grasp frame from q to MoveTarget(belief), and holds.
world::HandCommand PlanAction(const Action& action, const common::JointModel& belief,
                              const ActionTiming& timing);

/// PlanAction() as the selector's reduced world asks for it: the command, when the hand has
/// closed, and the move's goal, MoveTarget(belief), for the object's joint `joint_index` (the one
/// `belief` describes).
world::ActionRollout PlanRollout(const Action& action, const common::JointModel& belief,
                                 int joint_index, const ActionTiming& timing);

/// The believed joint of `object`'s joint `joint_index` when the whole range is known (scripted
/// runs and tests): axis and point in the world at the object's initial configuration.
common::JointModel GroundTruthJointModel(const world::ArticulatedObject& object, int joint_index);

}  // namespace ipsim::robot
