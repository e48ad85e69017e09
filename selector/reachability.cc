#include "selector/reachability.h"

#include <algorithm>
#include <cmath>

#include "common/random.h"
#include "robot/arm_impedance.h"

namespace ipsim::selector {

namespace {

/// The times CheckReach() solves at: every knot, and poses_between_knots between two.
std::vector<double> CheckedTimes(const ArmReach& reach, const world::HandCommand& command) {
  std::vector<double> times;
  const int between = std::max(0, reach.poses_between_knots);
  for (size_t knot = 0; knot < command.times.size(); ++knot) {
    if (knot == 0) {
      times.push_back(command.times[0]);
      continue;
    }
    for (int sub = 0; sub <= between; ++sub)
      times.push_back(command.times[knot - 1] +
                      (command.times[knot] - command.times[knot - 1]) * (sub + 1) / (between + 1));
  }
  return times;
}

}  // namespace

bool WristAdmits(const ArmReach& reach, const world::HandCommand& command, double* t_out) {
  if (!reach.wrist) return true;
  const common::Pose X_AW = reach.X_WA.inverse();
  const common::Pose X_HT = reach.X_TH.inverse();
  for (double t : CheckedTimes(reach, command)) {
    common::Pose X_WH;
    Eigen::Vector3d w, v;
    command.At(t, &X_WH, &w, &v);
    if (!reach.wrist->Admits(X_AW * X_WH * X_HT, reach.wrist_slack)) {
      if (t_out) *t_out = t;
      return false;
    }
  }
  return true;
}

ReachCheck CheckReach(const ArmReach& reach, const world::HandCommand& command) {
  ReachCheck check;
  if (command.times.empty()) {
    check.reason = "the command has no pose";
    return check;
  }
  if (double t = 0.0; !WristAdmits(reach, command, &t)) {
    check.reason = "the hand pose at t = " + std::to_string(t) +
                   " s is out of reach (the wrist centre would lie outside " +
                   std::to_string(reach.wrist->min_distance) + "-" +
                   std::to_string(reach.wrist->max_distance) + " m of the shoulder)";
    return check;
  }
  const common::Pose X_AW = reach.X_WA.inverse();
  const common::Pose X_HT = reach.X_TH.inverse();
  Eigen::VectorXd seed = reach.q_start;
  robot::InverseKinematicsOptions ik = reach.ik;
  for (double t : CheckedTimes(reach, command)) {
    common::Pose X_WH;
    Eigen::Vector3d w, v;
    command.At(t, &X_WH, &w, &v);
    ik.seed = common::DeriveSeed(reach.ik.seed, static_cast<std::uint64_t>(check.solves));
    ik.max_restarts = check.solves == 0 ? reach.first_pose_restarts : reach.ik.max_restarts;
    const robot::InverseKinematicsResult solution =
        robot::SolveInverseKinematics(reach.arm, X_AW * X_WH * X_HT, seed, ik);
    ++check.solves;
    if (!solution.success) {
      check.reason = "the hand pose at t = " + std::to_string(t) + " s is out of reach (" +
                     solution.failure_reason + ")";
      return check;
    }
    if (check.solves > 1 && (solution.q - seed).cwiseAbs().maxCoeff() > reach.max_joint_jump) {
      check.reason = "the path at t = " + std::to_string(t) + " s needs a reconfiguration";
      return check;
    }
    seed = solution.q;
    check.times.push_back(t);
    check.q.push_back(solution.q);
  }
  check.feasible = true;
  return check;
}

Eigen::VectorXd ReachCheck::ConfigurationAt(double t) const {
  if (t <= times.front() || times.size() == 1) return q.front();
  if (t >= times.back()) return q.back();
  const size_t i =
      static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const double s = (t - times[i]) / (times[i + 1] - times[i]);
  return (1.0 - s) * q[i] + s * q[i + 1];
}

void AttachArmImpedance(const ArmReach& reach, const ReachCheck& check, double time_shift,
                        world::HandCommand* command) {
  if (reach.gains.stiffness.size() == 0 || !check.feasible || check.q.empty()) return;
  command->wrist.clear();
  for (double t : command->times)
    command->wrist.push_back(robot::HandImpedance(
        reach.arm, reach.X_WA, reach.X_TH, check.ConfigurationAt(t + time_shift), reach.gains));
}

world::TriangleMesh WithinReach(const ArmReach& reach, const world::TriangleMesh& mesh_W,
                                double hand_extent) {
  const Eigen::Vector3d p_WJ1 = reach.X_WA * reach.arm.p_BoJ1o_B();
  const double radius = reach.arm.reach() + reach.X_TH.p.norm() + hand_extent;
  world::TriangleMesh kept;
  kept.vertices = mesh_W.vertices;
  for (const Eigen::Vector3i& t : mesh_W.triangles)
    for (int k = 0; k < 3; ++k)
      if ((mesh_W.vertices[t[k]] - p_WJ1).norm() <= radius) {
        kept.triangles.push_back(t);
        break;
      }
  return kept;
}

}  // namespace ipsim::selector
