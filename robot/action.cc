#include "robot/action.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace ipsim::robot {

double MoveTarget(const common::JointModel& joint) {
  return std::abs(joint.range_upper - joint.q) >= std::abs(joint.q - joint.range_lower)
             ? joint.range_upper
             : joint.range_lower;
}

Action HookGrasp(const Eigen::Vector3d& p_W_bar, const Eigen::Vector3d& bar_axis_W,
                 const Eigen::Vector3d& approach_W, double bar_radius, double height_in_hand,
                 double clearance) {
  Action action;
  const Eigen::Vector3d z = approach_W.normalized();
  const Eigen::Vector3d x = (bar_axis_W - bar_axis_W.dot(z) * z).normalized();
  action.X_WG.R.col(0) = x;
  action.X_WG.R.col(1) = z.cross(x);
  action.X_WG.R.col(2) = z;
  action.X_WG.p = p_W_bar - z * (bar_radius + clearance) - z.cross(x) * height_in_hand;
  action.approach_W = z;
  return action;
}

world::HandCommand PlanAction(const Action& action, const common::JointModel& belief,
                              const ActionTiming& timing) {
  if (!(timing.reach >= 0.0 && timing.close > 0.0 && timing.move > 0.0 && timing.hold >= 0.0))
    throw std::invalid_argument(
        "action timing: close and move must be positive, reach and hold not negative");
  world::HandCommand command;
  double t = 0.0;
  if (timing.reach > 0.0) {
    common::Pose pre_grasp = action.X_WG;
    pre_grasp.p -= action.approach_W.normalized() * timing.pre_grasp_distance;
    command.times = {t};
    command.X_WH = {pre_grasp};
    t += timing.reach;
  }
  command.times.push_back(t);
  command.X_WH.push_back(action.X_WG);
  t += timing.close;
  command.times.push_back(t);
  command.X_WH.push_back(action.X_WG);
  const double dq = MoveTarget(belief) - belief.q;
  // The two slow pulls cover at most a tenth of the move; a revolute joint's speed is the grasp's
  // along its arc.
  double dq_take_up = 0.0;
  if (timing.take_up > 0.0) {
    double lever = 1.0;
    if (belief.type == common::JointType::kRevolute)
      lever =
          std::max(1e-3, (action.X_WG.p - belief.point_W).cross(belief.axis_W.normalized()).norm());
    const double pull = std::copysign(
        std::min(timing.take_up_speed * timing.take_up / lever, 0.05 * std::abs(dq)), dq);
    t += timing.take_up;
    command.times.push_back(t);
    command.X_WH.push_back(common::JointMotion(belief, pull) * action.X_WG);
    if (timing.take_up_pause > 0.0) {
      t += timing.take_up_pause;
      command.times.push_back(t);
      command.X_WH.push_back(command.X_WH.back());
    }
    t += timing.take_up;
    dq_take_up = 2.0 * pull;
    command.times.push_back(t);
    command.X_WH.push_back(common::JointMotion(belief, dq_take_up) * action.X_WG);
  }
  for (int k = 1; k <= timing.move_knots; ++k) {
    const double s = static_cast<double>(k) / timing.move_knots;
    command.times.push_back(t + s * timing.move);
    command.X_WH.push_back(common::JointMotion(belief, dq_take_up + s * (dq - dq_take_up)) *
                           action.X_WG);
  }
  t += timing.move;
  if (timing.hold > 0.0) {
    command.times.push_back(t + timing.hold);
    command.X_WH.push_back(command.X_WH.back());
  }
  command.pressure.times = {timing.reach, timing.reach + timing.close};
  command.pressure.values = {0.0, timing.pressure};
  return command;
}

world::ActionRollout PlanRollout(const Action& action, const common::JointModel& belief,
                                 int joint_index, const ActionTiming& timing) {
  world::ActionRollout rollout;
  rollout.command = PlanAction(action, belief, timing);
  rollout.closed_time = timing.reach + timing.close;
  rollout.goal_joint = joint_index;
  rollout.q_goal = MoveTarget(belief);
  return rollout;
}

common::JointModel GroundTruthJointModel(const world::ArticulatedObject& object, int joint_index) {
  const world::Joint& joint = object.joints.at(joint_index);
  // The joint frame in the world at the initial configuration.
  const common::Pose X_WJ =
      world::JointFrameInWorld(object, world::LinkPosesAtRest(object), joint_index);
  common::JointModel belief;
  belief.type = joint.type;
  belief.axis_W = X_WJ.R * joint.axis_J;
  belief.point_W = X_WJ.p;
  belief.q = joint.q0;
  if (joint.limits) {
    belief.range_lower = joint.limits->lower;
    belief.range_upper = joint.limits->upper;
  }
  return belief;
}

}  // namespace ipsim::robot
