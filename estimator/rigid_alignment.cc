#include "estimator/rigid_alignment.h"

#include <Eigen/SVD>

namespace ipsim::estimator {

std::optional<Eigen::Isometry3d> AlignPoints(const std::vector<Eigen::Vector3d>& p_A,
                                             const std::vector<Eigen::Vector3d>& p_B,
                                             double min_spread_m2) {
  const size_t n = p_A.size();
  if (n != p_B.size() || n < 3) return std::nullopt;
  Eigen::Vector3d mean_A = Eigen::Vector3d::Zero(), mean_B = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mean_A += p_A[i];
    mean_B += p_B[i];
  }
  mean_A /= static_cast<double>(n);
  mean_B /= static_cast<double>(n);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // Σ (a - ā)(b - b̄)ᵀ / n
  for (size_t i = 0; i < n; ++i) covariance += (p_A[i] - mean_A) * (p_B[i] - mean_B).transpose();
  covariance /= static_cast<double>(n);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (!(svd.singularValues()(1) > min_spread_m2)) return std::nullopt;
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1.0;
  Eigen::Isometry3d X_AB = Eigen::Isometry3d::Identity();
  X_AB.linear() = svd.matrixU() * S * svd.matrixV().transpose();
  X_AB.translation() = mean_A - X_AB.linear() * mean_B;
  return X_AB;
}

}  // namespace ipsim::estimator
