#pragma once

/// @file
/// The few Lie-group maps the estimator's filters need on SO(3), SE(3) and the unit sphere S²:
/// exponential and logarithm, and a tangent basis of S² so that an axis has a 2-D covariance
/// without the singularities of angle parametrizations.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ipsim::estimator {

/// The 6-D tangent vector [ω; v] of SE(3): rotation vector first, then translation part.
using Vector6d = Eigen::Matrix<double, 6, 1>;
/// A 6x6 covariance over the [ω; v] tangent space.
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// The skew-symmetric matrix [w]x with [w]x a = w × a.
Eigen::Matrix3d Skew(const Eigen::Vector3d& w);

/// The rotation exp([w]x) of the rotation vector w (angle |w| about w/|w|); exact near zero.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);

/// The rotation vector w of R with |w| in [0, π]; exact near the identity and near π.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

/// exp of the SE(3) tangent [ω; v] (rotation first).
Eigen::Isometry3d ExpSE3(const Vector6d& xi);

/// log of the rigid transform X, the inverse of ExpSE3.
Vector6d LogSE3(const Eigen::Isometry3d& X);

/// An orthonormal basis (columns) of the plane tangent to S² at the unit vector n, chosen
/// continuously away from the one direction where the choice flips (n = -z), and never singular.
Eigen::Matrix<double, 3, 2> TangentBasisS2(const Eigen::Vector3d& n);

/// The unit vector reached from n by moving along the tangent vector B(n) δ on S² (the sphere's
/// exponential map), with B = TangentBasisS2(n).
Eigen::Vector3d RetractS2(const Eigen::Vector3d& n, const Eigen::Vector2d& delta);

/// The angle between two axes, radians in [0, π/2] when `sign_free` (an axis and its opposite
/// are the same line), else in [0, π].
double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool sign_free);

}  // namespace ipsim::estimator
