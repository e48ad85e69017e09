#include "robot/wrist_reach.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "common/random.h"

namespace ipsim::robot {
namespace {

/// The point nearest (in the least-squares sense) to the lines through origins[i] along the unit
/// axes[i], and the largest distance of it from any of them; unset where the lines are (nearly)
/// parallel, so that no point is determined.
std::optional<std::pair<Eigen::Vector3d, double>> NearestPointToLines(
    const std::vector<Eigen::Vector3d>& origins, const std::vector<Eigen::Vector3d>& axes) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < origins.size(); ++i) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - axes[i] * axes[i].transpose();
    A += P;
    b += P * origins[i];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(A);
  if (!(eigen.eigenvalues().minCoeff() > 1e-6)) return std::nullopt;
  const Eigen::Vector3d p = A.ldlt().solve(b);
  double worst = 0.0;
  for (size_t i = 0; i < origins.size(); ++i) {
    const Eigen::Vector3d off = p - origins[i];
    worst = std::max(worst, (off - axes[i] * axes[i].dot(off)).norm());
  }
  return std::make_pair(p, worst);
}

}  // namespace

std::optional<WristReach> FindWristReach(const ArmKinematics& arm, double tolerance, int samples) {
  const int n = arm.num_joints();
  if (n < 6) return std::nullopt;
  // Joint i at the fraction s of its range (an unlimited joint's over a turn).
  const auto at_fraction = [&](int i, double s) {
    const double lower =
        std::isfinite(arm.joint_limits().lower[i]) ? arm.joint_limits().lower[i] : -M_PI;
    const double upper =
        std::isfinite(arm.joint_limits().upper[i]) ? arm.joint_limits().upper[i] : M_PI;
    return lower + s * (upper - lower);
  };
  // Joint axes in B at a generic configuration (inside the ranges, away from the singular zero
  // pose where unrelated axes may happen to meet).
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = at_fraction(i, 0.37);
  const Eigen::MatrixXd J = arm.GeometricJacobian(q);
  const std::vector<common::Pose> X_BL = arm.LinkPoses(q);
  auto meeting_point = [&](int first) -> std::optional<Eigen::Vector3d> {
    std::vector<Eigen::Vector3d> origins, axes;
    for (int i = first; i < first + 3; ++i) {
      const Eigen::Vector3d axis = J.block<3, 1>(0, i);
      if (!(axis.norm() > 0.5)) return std::nullopt;  // A prismatic joint.
      origins.push_back(X_BL[i].p);
      axes.push_back(axis.normalized());
    }
    const auto nearest = NearestPointToLines(origins, axes);
    if (!nearest || nearest->second > tolerance) return std::nullopt;
    return nearest->first;
  };
  const std::optional<Eigen::Vector3d> shoulder_B = meeting_point(0);
  const std::optional<Eigen::Vector3d> wrist_B = meeting_point(n - 3);
  if (!shoulder_B || !wrist_B) return std::nullopt;
  WristReach reach;
  reach.p_BSo_B = *shoulder_B;
  reach.p_TWc_T = arm.ForwardKinematics(q).inverse() * *wrist_B;
  reach.min_distance = std::numeric_limits<double>::infinity();
  reach.max_distance = 0.0;
  common::SplitMix64 rng(0x3a1d'5e7c'9b0f'2468ULL);
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) q[i] = at_fraction(i, rng.Uniform01());
    const double d = reach.WristDistance(arm.ForwardKinematics(q));
    reach.min_distance = std::min(reach.min_distance, d);
    reach.max_distance = std::max(reach.max_distance, d);
  }
  return reach;
}

}  // namespace ipsim::robot
