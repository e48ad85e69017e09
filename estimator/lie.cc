#include "estimator/lie.h"

#include <algorithm>
#include <cmath>

namespace ipsim::estimator {

Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = Skew(w);
  double a, b;  // sin(θ)/θ and (1 - cos θ)/θ²
  if (theta2 < 1e-10) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  // The quaternion route is accurate at both ends of [0, π], unlike acos of the trace.
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;  // θ ≈ 2 sin(θ/2) here
  const double theta = 2.0 * std::atan2(s, q.w());
  return theta / s * v;
}

namespace {

// The left Jacobian V of SO(3): t = V v in ExpSE3.
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& w) {
  const double theta2 = w.squaredNorm();
  const Eigen::Matrix3d W = Skew(w);
  double b, c;  // (1 - cos θ)/θ² and (θ - sin θ)/θ³
  if (theta2 < 1e-10) {
    b = 0.5 - theta2 / 24.0;
    c = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    const double theta = std::sqrt(theta2);
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Eigen::Matrix3d::Identity() + b * W + c * W * W;
}

}  // namespace

Eigen::Isometry3d ExpSE3(const Vector6d& xi) {
  const Eigen::Vector3d w = xi.head<3>();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = ExpSO3(w);
  X.translation() = LeftJacobianSO3(w) * xi.tail<3>();
  return X;
}

Vector6d LogSE3(const Eigen::Isometry3d& X) {
  const Eigen::Vector3d w = LogSO3(X.linear());
  Vector6d xi;
  xi.head<3>() = w;
  xi.tail<3>() = LeftJacobianSO3(w).inverse() * X.translation();
  return xi;
}

Eigen::Matrix<double, 3, 2> TangentBasisS2(const Eigen::Vector3d& n) {
  // Rotate the basis (x, y) of the tangent plane at +z onto n along the great circle; the
  // formula only degenerates at n = -z, where a basis built from x at n is used instead.
  // 1 + z is formed without cancellation on the southern hemisphere, so the basis stays
  // orthonormal to rounding right up to the pole.
  Eigen::Matrix<double, 3, 2> B;
  const double one_plus_z =
      n.z() >= 0 ? 1.0 + n.z() : (n.x() * n.x() + n.y() * n.y()) / (1.0 - n.z());
  if (one_plus_z < 1e-12) {
    B.col(0) = (Eigen::Vector3d::UnitX() - n.x() * n).normalized();
    B.col(1) = n.cross(B.col(0));
    return B;
  }
  const double k = 1.0 / one_plus_z;
  B.col(0) = Eigen::Vector3d(1.0 - k * n.x() * n.x(), -k * n.x() * n.y(), -n.x());
  B.col(1) = Eigen::Vector3d(-k * n.x() * n.y(), 1.0 - k * n.y() * n.y(), -n.y());
  return B;
}

Eigen::Vector3d RetractS2(const Eigen::Vector3d& n, const Eigen::Vector2d& delta) {
  const Eigen::Vector3d t = TangentBasisS2(n) * delta;
  const double angle = t.norm();
  if (angle < 1e-15) return n;
  return (std::cos(angle) * n + std::sin(angle) / angle * t).normalized();
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool sign_free) {
  const Eigen::Vector3d an = a.normalized(), bn = b.normalized();
  double angle = std::atan2(an.cross(bn).norm(), an.dot(bn));
  if (sign_free) angle = std::min(angle, M_PI - angle);
  return angle;
}

}  // namespace ipsim::estimator
