#include "robot/wam_kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "common/random.h"

namespace ipsim::robot {
namespace {

using common::Pose;

constexpr double kPi = std::numbers::pi;

Pose RotationZ(double angle) {
  return {Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
          Eigen::Vector3d::Zero()};
}

Pose RotationX(double angle) {
  return {Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix(),
          Eigen::Vector3d::Zero()};
}

Pose Translation(const Eigen::Vector3d& p) { return {Eigen::Matrix3d::Identity(), p}; }

/// Rz(q + offset) Tz(d) Tx(a) Rx(alpha).
Pose DhTransform(const DhParameters& row, double q) {
  return RotationZ(q + row.theta_offset) * Translation(Eigen::Vector3d(row.a, 0.0, row.d)) *
         RotationX(row.alpha);
}

void CheckDhSize(const Eigen::VectorXd& q) {
  if (q.size() != 7)
    throw std::invalid_argument("DH forward kinematics needs 7 joint angles, got " +
                                std::to_string(q.size()));
}

/// The rotation vector (axis times angle, in [0, pi]) that turns R_BT into R_BTarget, in B.
Eigen::Vector3d RotationError(const Eigen::Matrix3d& R_BTarget, const Eigen::Matrix3d& R_BT) {
  const Eigen::AngleAxisd error(Eigen::Matrix3d(R_BTarget * R_BT.transpose()));
  return error.angle() * error.axis();
}

Eigen::Vector3d CapNorm(const Eigen::Vector3d& v, double max_norm) {
  const double norm = v.norm();
  return norm > max_norm ? Eigen::Vector3d(v * (max_norm / norm)) : v;
}

/// The tracking errors of one configuration.
struct PoseError {
  Eigen::Vector3d rotation;     // Rotation vector, B.
  Eigen::Vector3d translation;  // p_target - p_BTo_B.
  double position() const { return translation.norm(); }
  double orientation() const { return rotation.norm(); }
  double cost() const { return 0.5 * (rotation.squaredNorm() + translation.squaredNorm()); }
};

PoseError ErrorAt(const ArmKinematics& arm, const Pose& X_BTarget, const Eigen::VectorXd& q) {
  const Pose X_BT = arm.ForwardKinematics(q);
  return {RotationError(X_BTarget.R, X_BT.R), X_BTarget.p - X_BT.p};
}

bool Converged(const PoseError& error, const InverseKinematicsOptions& options) {
  return error.position() <= options.position_tolerance &&
         error.orientation() <= options.orientation_tolerance;
}

/// The result of one damped-least-squares descent.
struct Attempt {
  Eigen::VectorXd q;
  PoseError error;
  int iterations = 0;
  bool success = false;
};

/// One Levenberg-Marquardt step: solve (J^T J + lambda I) dq = J^T e over the free joints. A
/// joint at a bound whose step points outwards is frozen and the step recomputed, so that the
/// other joints make up for it instead of the clamp silently discarding part of the step.
Eigen::VectorXd LimitedStep(const ArmKinematics& arm, const Eigen::VectorXd& q,
                            const Eigen::MatrixXd& J, const Eigen::Matrix<double, 6, 1>& e,
                            double damping, double max_joint_step) {
  const int n = arm.num_joints();
  const JointRanges& limits = arm.joint_limits();
  std::vector<bool> frozen(n, false);
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
  for (int pass = 0; pass <= n; ++pass) {
    Eigen::MatrixXd J_free = J;
    for (int i = 0; i < n; ++i)
      if (frozen[i]) J_free.col(i).setZero();
    const Eigen::MatrixXd H =
        J_free.transpose() * J_free + damping * Eigen::MatrixXd::Identity(n, n);
    dq = H.ldlt().solve(J_free.transpose() * e);
    bool newly_frozen = false;
    for (int i = 0; i < n; ++i) {
      if (frozen[i]) continue;
      const bool pushes_below = q[i] <= limits.lower[i] && dq[i] < 0.0;
      const bool pushes_above = q[i] >= limits.upper[i] && dq[i] > 0.0;
      if (pushes_below || pushes_above) frozen[i] = newly_frozen = true;
    }
    if (!newly_frozen) break;
  }
  const double largest = dq.cwiseAbs().maxCoeff();
  if (largest > max_joint_step) dq *= max_joint_step / largest;
  return dq;
}

Attempt Descend(const ArmKinematics& arm, const Pose& X_BTarget, Eigen::VectorXd q,
                const InverseKinematicsOptions& options) {
  Attempt attempt;
  PoseError error = ErrorAt(arm, X_BTarget, q);
  attempt.q = q;
  attempt.error = error;
  double stall_reference = error.cost();
  int since_progress = 0;
  for (int iteration = 0;; ++iteration) {
    if (error.cost() < attempt.error.cost()) {
      attempt.q = q;
      attempt.error = error;
    }
    if (Converged(error, options)) {
      attempt.q = q;
      attempt.error = error;
      attempt.success = true;
      attempt.iterations = iteration;
      return attempt;
    }
    if (iteration == options.max_iterations) {
      attempt.iterations = iteration;
      return attempt;
    }
    if (error.cost() < options.stall_ratio * stall_reference) {
      stall_reference = error.cost();
      since_progress = 0;
    } else if (++since_progress >= options.stall_iterations) {
      attempt.iterations = iteration;
      return attempt;
    }
    Eigen::Matrix<double, 6, 1> e;
    e << CapNorm(error.rotation, options.max_orientation_step),
        CapNorm(error.translation, options.max_position_step);
    // Sugihara's damping 0.5 |e|^2 + floor: large far from the target (robust near
    // singularities), down to the floor at it (fast final convergence).
    const double damping = 0.5 * e.squaredNorm() + options.damping_floor;
    const Eigen::VectorXd dq =
        LimitedStep(arm, q, arm.GeometricJacobian(q), e, damping, options.max_joint_step);
    if (!dq.allFinite()) {
      attempt.iterations = iteration;
      return attempt;
    }
    q = arm.ClampToLimits(q + dq);
    error = ErrorAt(arm, X_BTarget, q);
  }
}

std::string Format(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

/// Where random restarts sample an unlimited joint.
double SamplingBound(double bound, double fallback) {
  return std::isfinite(bound) ? bound : fallback;
}

}  // namespace

std::array<DhParameters, 7> WamDhTable() {
  const double half_pi = kPi / 2.0;
  return {{{0.0, -half_pi, 0.0, 0.0},
           {0.0, half_pi, 0.0, 0.0},
           {0.045, -half_pi, 0.55, 0.0},
           {-0.045, half_pi, 0.0, 0.0},
           {0.0, -half_pi, 0.3, 0.0},
           {0.0, half_pi, 0.0, 0.0},
           {0.0, 0.0, 0.06, 0.0}}};
}

JointRanges WamJointRanges() {
  JointRanges limits;
  limits.lower.resize(7);
  limits.upper.resize(7);
  limits.lower << -2.6, -2.0, -2.8, -0.9, -4.76, -1.6, -3.0;
  limits.upper << 2.6, 2.0, 2.8, 3.1, 1.24, 1.6, 3.0;
  return limits;
}

std::array<Pose, 7> DhFramePoses(const std::array<DhParameters, 7>& table,
                                 const Eigen::VectorXd& q) {
  CheckDhSize(q);
  std::array<Pose, 7> frames;
  Pose X_0F;
  for (int i = 0; i < 7; ++i) {
    X_0F = X_0F * DhTransform(table[i], q[i]);
    frames[i] = X_0F;
  }
  return frames;
}

Pose DhForwardKinematics(const std::array<DhParameters, 7>& table, const Eigen::VectorXd& q) {
  return DhFramePoses(table, q)[6];
}

ArmKinematics::ArmKinematics(const world::ArticulatedObject& object, const std::string& base_link,
                             const std::string& tip_link) {
  if (object.FindLink(base_link) < 0)
    throw std::invalid_argument("arm '" + object.name + "': no base link '" + base_link + "'");
  if (object.FindLink(tip_link) < 0)
    throw std::invalid_argument("arm '" + object.name + "': no tip link '" + tip_link + "'");
  // Tip to base, each link's parent joint in turn.
  std::vector<const world::Joint*> path;
  for (std::string link = tip_link; link != base_link;) {
    const auto parent = std::find_if(object.joints.begin(), object.joints.end(),
                                     [&](const world::Joint& j) { return j.child == link; });
    if (parent == object.joints.end())
      throw std::invalid_argument("arm '" + object.name + "': link '" + base_link +
                                  "' is not an ancestor of '" + tip_link + "'");
    if (path.size() > object.joints.size())
      throw std::invalid_argument("arm '" + object.name + "': joints form a cycle");
    path.push_back(&*parent);
    link = parent->parent;
  }
  std::reverse(path.begin(), path.end());

  Pose X_fixed;  // Rigid joints accumulated since the last movable joint's child frame.
  std::vector<double> lower, upper;
  for (const world::Joint* joint : path) {
    if (joint->type == common::JointType::kRigid) {
      X_fixed = X_fixed * joint->X_PJ;
      continue;
    }
    joints_.push_back({X_fixed * joint->X_PJ, joint->axis_J.normalized(),
                       joint->type == common::JointType::kRevolute});
    X_fixed = Pose();
    joint_names_.push_back(joint->name);
    link_names_.push_back(joint->child);
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    lower.push_back(joint->limits ? joint->limits->lower : -kInfinity);
    upper.push_back(joint->limits ? joint->limits->upper : kInfinity);
  }
  if (joints_.empty())
    throw std::invalid_argument("arm '" + object.name + "': no revolute or prismatic joint from '" +
                                base_link + "' to '" + tip_link + "'");
  X_LastT_ = X_fixed;
  limits_.lower = Eigen::Map<const Eigen::VectorXd>(lower.data(), lower.size());
  limits_.upper = Eigen::Map<const Eigen::VectorXd>(upper.data(), upper.size());

  // A revolute joint keeps its child's origin on a sphere about the joint origin; a prismatic
  // one moves it by at most its range, so an unlimited prismatic joint leaves reach unbounded.
  p_BoJ1o_B_ = joints_[0].X_PJ.p;
  reach_ = 0.0;
  for (int i = 0; i < num_joints(); ++i) {
    if (i > 0) reach_ += joints_[i].X_PJ.p.norm();
    if (!joints_[i].revolute)
      reach_ += std::max(std::abs(limits_.lower[i]), std::abs(limits_.upper[i]));
  }
  reach_ += X_LastT_.p.norm();
}

void ArmKinematics::CheckSize(const Eigen::VectorXd& q) const {
  if (q.size() != num_joints())
    throw std::invalid_argument("arm has " + std::to_string(num_joints()) + " joints, q has " +
                                std::to_string(q.size()) + " entries");
}

Pose ArmKinematics::JointMotion(const ChainJoint& joint, double q) {
  if (joint.revolute)
    return {Eigen::AngleAxisd(q, joint.axis_J).toRotationMatrix(), Eigen::Vector3d::Zero()};
  return Translation(q * joint.axis_J);
}

bool ArmKinematics::IsWithinLimits(const Eigen::VectorXd& q, double tolerance) const {
  CheckSize(q);
  for (int i = 0; i < num_joints(); ++i)
    if (!(q[i] >= limits_.lower[i] - tolerance && q[i] <= limits_.upper[i] + tolerance))
      return false;
  return true;
}

Eigen::VectorXd ArmKinematics::ClampToLimits(const Eigen::VectorXd& q) const {
  CheckSize(q);
  return q.cwiseMax(limits_.lower).cwiseMin(limits_.upper);
}

std::vector<Pose> ArmKinematics::LinkPoses(const Eigen::VectorXd& q) const {
  CheckSize(q);
  std::vector<Pose> poses;
  poses.reserve(joints_.size());
  Pose X_BL;
  for (int i = 0; i < num_joints(); ++i) {
    X_BL = X_BL * joints_[i].X_PJ * JointMotion(joints_[i], q[i]);
    poses.push_back(X_BL);
  }
  return poses;
}

Pose ArmKinematics::ForwardKinematics(const Eigen::VectorXd& q) const {
  return LinkPoses(q).back() * X_LastT_;
}

Eigen::MatrixXd ArmKinematics::GeometricJacobian(const Eigen::VectorXd& q) const {
  CheckSize(q);
  const int n = num_joints();
  std::vector<Eigen::Vector3d> axes_B(n), origins_B(n);
  Pose X_BL;
  for (int i = 0; i < n; ++i) {
    const Pose X_BJ = X_BL * joints_[i].X_PJ;
    axes_B[i] = X_BJ.R * joints_[i].axis_J;
    origins_B[i] = X_BJ.p;
    X_BL = X_BJ * JointMotion(joints_[i], q[i]);
  }
  const Eigen::Vector3d p_BoTo_B = (X_BL * X_LastT_).p;
  Eigen::MatrixXd J(6, n);
  for (int i = 0; i < n; ++i) {
    if (joints_[i].revolute) {
      J.col(i) << axes_B[i], axes_B[i].cross(p_BoTo_B - origins_B[i]);
    } else {
      J.col(i) << Eigen::Vector3d::Zero(), axes_B[i];
    }
  }
  return J;
}

InverseKinematicsResult SolveInverseKinematics(const ArmKinematics& arm, const Pose& X_BT_target,
                                               const Eigen::VectorXd& q_seed,
                                               const InverseKinematicsOptions& options) {
  if (q_seed.size() != arm.num_joints())
    throw std::invalid_argument("inverse kinematics: seed has " + std::to_string(q_seed.size()) +
                                " entries, the arm has " + std::to_string(arm.num_joints()) +
                                " joints");
  if (!q_seed.allFinite()) throw std::invalid_argument("inverse kinematics: seed is not finite");

  InverseKinematicsResult result;
  const Eigen::VectorXd q_start = arm.ClampToLimits(q_seed);
  auto fail_at_seed = [&](const std::string& reason) {
    result.q = q_start;
    const PoseError error = ErrorAt(arm, X_BT_target, q_start);
    result.position_error = error.position();
    result.orientation_error = error.orientation();
    // A non-finite target has no meaningful distance: report it as infinitely far, never NaN.
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    if (!std::isfinite(result.position_error)) result.position_error = kInfinity;
    if (!std::isfinite(result.orientation_error)) result.orientation_error = kInfinity;
    result.failure_reason = reason;
    return result;
  };
  if (!X_BT_target.R.allFinite() || !X_BT_target.p.allFinite())
    return fail_at_seed("target pose is not finite");
  const double distance = (X_BT_target.p - arm.p_BoJ1o_B()).norm();
  if (distance > arm.reach() + options.position_tolerance)
    return fail_at_seed("target is " + Format(distance) + " m from the first joint, beyond the " +
                        "arm's reach of " + Format(arm.reach()) + " m");

  common::SplitMix64 random(options.seed);
  const JointRanges& limits = arm.joint_limits();
  Attempt best_failure;
  bool have_failure = false;
  Attempt chosen;
  double chosen_distance = std::numeric_limits<double>::infinity();
  int successes = 0;
  const int attempts = 1 + std::max(0, options.max_restarts);
  for (int a = 0; a < attempts && successes < std::max(1, options.solutions_to_compare); ++a) {
    Eigen::VectorXd q_initial = q_start;
    if (a > 0) {
      ++result.restarts;
      for (int i = 0; i < arm.num_joints(); ++i)
        q_initial[i] = random.Uniform(SamplingBound(limits.lower[i], -kPi),
                                      SamplingBound(limits.upper[i], kPi));
    }
    Attempt attempt = Descend(arm, X_BT_target, q_initial, options);
    result.iterations += attempt.iterations;
    if (attempt.success) {
      ++successes;
      const double seed_distance = (attempt.q - q_start).squaredNorm();
      if (seed_distance < chosen_distance) {
        chosen_distance = seed_distance;
        chosen = std::move(attempt);
      }
    } else if (!have_failure || attempt.error.cost() < best_failure.error.cost()) {
      best_failure = std::move(attempt);
      have_failure = true;
    }
  }
  const Attempt& returned = successes > 0 ? chosen : best_failure;
  result.success = successes > 0;
  result.q = returned.q;
  result.position_error = returned.error.position();
  result.orientation_error = returned.error.orientation();
  if (!result.success)
    result.failure_reason = "no attempt reached the tolerances (" + std::to_string(attempts) +
                            " attempts, at most " + std::to_string(options.max_iterations) +
                            " iterations each); best: position error " +
                            Format(result.position_error) + " m, orientation error " +
                            Format(result.orientation_error) + " rad";
  return result;
}

}  // namespace ipsim::robot
