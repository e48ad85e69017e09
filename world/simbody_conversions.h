#pragma once

/// @file
/// Conversions between the world's Eigen-based types and Simbody's. World-internal.

#include <Simbody.h>

#include "world/articulated_object.h"

namespace ipsim::world {

inline SimTK::Vec3 ToVec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline Eigen::Vector3d ToEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

inline SimTK::Transform ToTransform(const common::Pose& X) {
  SimTK::Mat33 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = X.R(i, j);
  return SimTK::Transform(SimTK::Rotation(R, true), ToVec3(X.p));
}

inline common::Pose ToPose(const SimTK::Transform& X) {
  common::Pose pose;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pose.R(i, j) = X.R().asMat33()(i, j);
  pose.p = ToEigen(X.p());
  return pose;
}

/// A rigid body with `inertial`'s mass properties (given about the centre of mass in the body
/// frame; Simbody wants them about the body origin).
inline SimTK::Body::Rigid ToBody(const Inertial& inertial) {
  const Eigen::Matrix3d& I = inertial.I_Lcm_L;
  const SimTK::Inertia I_cm(SimTK::Vec3(I(0, 0), I(1, 1), I(2, 2)),
                            SimTK::Vec3(I(0, 1), I(0, 2), I(1, 2)));
  const SimTK::Vec3 com = ToVec3(inertial.p_LoLcm_L);
  return SimTK::Body::Rigid(
      SimTK::MassProperties(inertial.mass, com, I_cm.shiftFromMassCenter(-com, inertial.mass)));
}

}  // namespace ipsim::world
