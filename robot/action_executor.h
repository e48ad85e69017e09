#pragma once

/// @file
/// Executing a planned action on a robot Backend: the hand poses of the plan become joint set
/// points through inverse kinematics, checked for feasibility before the arm moves.

#include <functional>
#include <string>

#include "robot/backend.h"
#include "robot/wam_kinematics.h"
#include "world/soft_hand.h"
#include "world/time_series.h"

namespace ipsim::robot {

/// How to execute.
struct ExecutionOptions {
  double command_period = 0.02;  ///< Seconds between set points (the controller runs at 500 Hz).
  double transfer_time = 1.0;    ///< Seconds to move from the current pose to the plan's start.
  /// Largest joint change between two set points of a continuous path; more means the path
  /// needs a reconfiguration of the arm and is infeasible as a motion.
  double max_joint_jump = 0.3;  ///< rad.
  /// The inverse kinematics of each set point; set point k's random restarts draw from the
  /// sub-stream DeriveSeed(ik.seed, k) (a scenario roots ik.seed at its
  /// RandomStream::kInverseKinematics).
  InverseKinematicsOptions ik;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("transfer_time", &transfer_time)
                 .Unit("s")
                 .Positive()
                 .Doc("Joint-space motion from the current configuration to the plan's start."));
    a->Visit(Field("command_period", &command_period)
                 .Unit("s")
                 .Positive()
                 .Doc("Between IK set points (the controller itself runs at 500 Hz)."));
    a->Visit(Field("max_joint_jump", &max_joint_jump)
                 .Unit("rad")
                 .Positive()
                 .Doc("Largest joint change between two set points of a continuous path."));
    a->Visit(Field("ik", &ik).Doc("Inverse kinematics of every set point."));
  }
};

/// The outcome of ExecuteAction().
struct ExecutionResult {
  enum class Status {
    kOk,          ///< Executed to the end.
    kInfeasible,  ///< A pose of the plan is out of the arm's reach (nothing was executed).
    kFailed,      ///< The backend could not go on (e.g. the simulation diverged).
  };
  Status status = Status::kOk;
  std::string message;
  /// Columns: t; arm_q_<joint> (measured) and armset_q_<joint> (set point) per arm joint; ee_x,
  /// ee_y, ee_z (hand origin
  /// by forward kinematics of the measured q, world frame); ft_fx, ft_fy, ft_fz, ft_tx, ft_ty,
  /// ft_tz (wrist sensor, sensor frame); pressure (commanded).
  world::TimeSeries series;
};

/// The name used in outputs: "ok", "infeasible" or "failed".
const char* ToString(ExecutionResult::Status status);

/// Executes `plan` (hand poses X_WH over time and a pressure profile, see robot::PlanAction) on
/// `backend`, whose arm `arm` has its base at X_WA in the world and carries the hand frame at
/// X_TH from its tip. The plan's times are relative to the start of the plan, which follows a
/// joint-space transfer from the arm's current configuration. `after_step`, if set, is called
/// after every set point with the backend's time (for recording ground truth).
ExecutionResult ExecuteAction(Backend& backend, const ArmKinematics& arm, const common::Pose& X_WA,
                              const common::Pose& X_TH, const world::HandCommand& plan,
                              const ExecutionOptions& options,
                              const std::function<void(double)>& after_step = nullptr);

}  // namespace ipsim::robot
