#pragma once

/// @file
/// The one rigid-transform type of the project, in monogram notation (X_AB is frame B's pose in
/// frame A). Plain rotation matrix and translation, so that values round-trip bit for bit through
/// scenario files and logs.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ipsim::common {

/// A rigid transform X_AB (pose of frame B in frame A), stored as rotation and translation.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< R_AB.
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< p_AoBo_A, metres.

  /// X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const { return {R * X_BC.R, R * X_BC.p + p}; }
  /// Maps a point p_BQ given in B to p_AQ in A.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_BQ) const { return R * p_BQ + p; }
  /// X_BA.
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }

  /// A pose from a translation and roll-pitch-yaw angles in radians (extrinsic X-Y-Z, as URDF).
  static Pose FromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);
  /// The roll-pitch-yaw angles of R (URDF convention), in radians.
  Eigen::Vector3d rpy() const;

  /// The same transform as an Eigen isometry (for code written against Eigen's geometry module).
  Eigen::Isometry3d ToIsometry() const;
  /// The pose of an Eigen isometry (its linear part must be a rotation).
  static Pose FromIsometry(const Eigen::Isometry3d& X);
};

/// The matrix [a] with [a] b = a x b.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

}  // namespace ipsim::common
