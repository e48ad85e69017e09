#include "robot/action_executor.h"

#include <cmath>
#include <cstdint>
#include <sstream>

#include "common/random.h"

namespace ipsim::robot {

const char* ToString(ExecutionResult::Status status) {
  switch (status) {
    case ExecutionResult::Status::kOk:
      return "ok";
    case ExecutionResult::Status::kInfeasible:
      return "infeasible";
    case ExecutionResult::Status::kFailed:
      return "failed";
  }
  return "unknown";
}

namespace {

std::string Describe(const common::Pose& X) {
  std::ostringstream out;
  out << "[" << X.p.x() << ", " << X.p.y() << ", " << X.p.z() << "]";
  return out.str();
}

}  // namespace

ExecutionResult ExecuteAction(Backend& backend, const ArmKinematics& arm, const common::Pose& X_WA,
                              const common::Pose& X_TH, const world::HandCommand& plan,
                              const ExecutionOptions& options,
                              const std::function<void(double)>& after_step) {
  ExecutionResult result;
  const int n = arm.num_joints();
  result.series.columns.push_back("t");
  for (const char* prefix : {"arm_q_", "armset_q_"})
    for (const std::string& name : arm.joint_names())
      result.series.columns.push_back(prefix + name);
  for (const char* column :
       {"ee_x", "ee_y", "ee_z", "ft_fx", "ft_fy", "ft_fz", "ft_tx", "ft_ty", "ft_tz", "pressure"})
    result.series.columns.push_back(column);

  // Plan every set point first: an unreachable pose anywhere makes the whole action infeasible
  // before the arm moves.
  const common::Pose X_AW = X_WA.inverse();
  const common::Pose X_HT = X_TH.inverse();
  const double duration = plan.times.back() - plan.times.front();
  const int points = std::max(1, static_cast<int>(std::ceil(duration / options.command_period)));
  std::vector<Eigen::VectorXd> set_points;
  Eigen::VectorXd seed = backend.GetArmState().q;
  InverseKinematicsOptions ik = options.ik;
  for (int k = 0; k <= points; ++k) {
    const double t = plan.times.front() + duration * k / points;
    common::Pose X_WH;
    Eigen::Vector3d w, v;
    plan.At(t, &X_WH, &w, &v);
    // Each set point restarts from its own sub-stream, so that a solve's restarts do not depend
    // on how many draws the solves before it took.
    ik.seed = common::DeriveSeed(options.ik.seed, static_cast<std::uint64_t>(k));
    const InverseKinematicsResult solution =
        SolveInverseKinematics(arm, X_AW * X_WH * X_HT, seed, ik);
    if (!solution.success) {
      result.status = ExecutionResult::Status::kInfeasible;
      result.message = "hand pose at t = " + std::to_string(t) + " s, " + Describe(X_WH) +
                       " m, is unreachable: " + solution.failure_reason;
      return result;
    }
    if (k > 0 && (solution.q - seed).cwiseAbs().maxCoeff() > options.max_joint_jump) {
      result.status = ExecutionResult::Status::kInfeasible;
      result.message = "hand path at t = " + std::to_string(t) +
                       " s needs a reconfiguration of the arm (joint jump above " +
                       std::to_string(options.max_joint_jump) + " rad)";
      return result;
    }
    set_points.push_back(solution.q);
    seed = solution.q;
    // Along a continuous path only the nearest solution matters.
    ik.solutions_to_compare = 1;
  }

  const auto record = [&](const Eigen::VectorXd& q_set, double pressure) {
    const common::ArmState state = backend.GetArmState();
    const common::Wrench wrench = backend.GetWristWrench();
    const common::Pose X_WH = X_WA * arm.ForwardKinematics(state.q) * X_TH;
    std::vector<double> row{state.time};
    row.insert(row.end(), state.q.data(), state.q.data() + n);
    row.insert(row.end(), q_set.data(), q_set.data() + n);
    row.insert(row.end(), {X_WH.p.x(), X_WH.p.y(), X_WH.p.z(), wrench.force_S.x(),
                           wrench.force_S.y(), wrench.force_S.z(), wrench.torque_S.x(),
                           wrench.torque_S.y(), wrench.torque_S.z(), pressure});
    result.series.rows.push_back(std::move(row));
    if (after_step) after_step(state.time);
  };

  try {
    // Transfer: joint-space interpolation to the first set point with zero end speeds
    // (smoothstep), the hand open as the plan starts.
    const Eigen::VectorXd q_start = backend.GetArmState().q;
    const double t0 = backend.Now();
    const int transfer_points =
        std::max(1, static_cast<int>(std::ceil(options.transfer_time / options.command_period)));
    record(q_start, 0.0);
    backend.CommandHand(plan.pressure(plan.times.front()));
    for (int k = 1; k <= transfer_points; ++k) {
      const double s = static_cast<double>(k) / transfer_points;
      const double blend = s * s * (3.0 - 2.0 * s);
      const double blend_rate = 6.0 * s * (1.0 - s) / options.transfer_time;
      const Eigen::VectorXd q_set = q_start + blend * (set_points.front() - q_start);
      backend.CommandArm({q_set, blend_rate * (set_points.front() - q_start)});
      backend.AdvanceTo(t0 + options.transfer_time * s);
      record(q_set, plan.pressure(plan.times.front()));
    }
    // The plan itself.
    const double t1 = backend.Now();
    for (int k = 1; k <= points; ++k) {
      const double dt = duration / points;
      const Eigen::VectorXd qdot = (set_points[k] - set_points[k - 1]) / dt;
      const double plan_time = plan.times.front() + dt * k;
      const double pressure = plan.pressure(plan_time);
      backend.CommandArm({set_points[k], qdot});
      backend.CommandHand(pressure);
      backend.AdvanceTo(t1 + dt * k);
      record(set_points[k], pressure);
    }
  } catch (const BackendError& e) {
    result.status = ExecutionResult::Status::kFailed;
    result.message = e.what();
  }
  return result;
}

}  // namespace ipsim::robot
