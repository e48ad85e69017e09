#include "robot/arm_impedance.h"

#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "common/pose.h"

namespace ipsim::robot {
namespace {

/// The inverse of the symmetric positive semi-definite compliance C, its eigenvalues floored.
Eigen::Matrix<double, 6, 6> InvertCompliance(const Eigen::Matrix<double, 6, 6>& C) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(C);
  const Eigen::Matrix<double, 6, 1> lambda = eigen.eigenvalues();
  const double floor = 1e-9 * std::max(lambda.maxCoeff(), 0.0);
  Eigen::Matrix<double, 6, 1> inverse;
  for (int i = 0; i < 6; ++i) inverse[i] = 1.0 / std::max(lambda[i], floor);
  Eigen::Matrix<double, 6, 6> K =
      eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
  return 0.5 * (K + K.transpose());
}

}  // namespace

world::WristImpedance HandImpedance(const ArmKinematics& arm, const common::Pose& X_WA,
                                    const common::Pose& X_TH, const Eigen::VectorXd& q,
                                    const world::JointImpedanceGains& gains) {
  const int n = arm.num_joints();
  if (gains.stiffness.size() != n || gains.damping.size() != n)
    throw std::invalid_argument(
        "hand impedance: the gains need one stiffness and one damping "
        "per arm joint (" +
        std::to_string(n) + ")");
  if ((gains.stiffness.array() <= 0.0).any() || (gains.damping.array() <= 0.0).any() ||
      !gains.stiffness.allFinite() || !gains.damping.allFinite())
    throw std::invalid_argument("hand impedance: joint stiffness and damping must be positive");
  const common::Pose X_AT = arm.ForwardKinematics(q);
  const Eigen::MatrixXd J_T = arm.GeometricJacobian(q);
  // The hand origin's velocity is the tip's plus w x p_ToHo.
  const Eigen::Vector3d p_ToHo_A = X_AT.R * X_TH.p;
  Eigen::MatrixXd J_H = J_T;
  J_H.bottomRows(3) -= common::Skew(p_ToHo_A) * J_T.topRows(3);
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
  R.topLeftCorner<3, 3>() = X_WA.R;
  R.bottomRightCorner<3, 3>() = X_WA.R;
  const Eigen::MatrixXd J_W = R * J_H;
  world::WristImpedance impedance;
  impedance.stiffness =
      InvertCompliance(J_W * gains.stiffness.cwiseInverse().asDiagonal() * J_W.transpose());
  impedance.damping =
      InvertCompliance(J_W * gains.damping.cwiseInverse().asDiagonal() * J_W.transpose());
  return impedance;
}

}  // namespace ipsim::robot
