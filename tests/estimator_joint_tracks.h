#pragma once

// Synthetic tracks of a moving part for the joint-model tests: a drawer (prismatic) and a door
// (revolute) pulled open by a scripted interaction, free 6-DoF motion, and a part at rest, with
// Gaussian noise from the project's RNG.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/random.h"
#include "estimator/joint_measurement.h"
#include "estimator/lie.h"

namespace ipsim::testing {

/// Ground truth of a synthetic joint track.
struct SyntheticJoint {
  bool revolute = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();      ///< Unit.
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< On a revolute axis.
  Eigen::Vector3d p0 = Eigen::Vector3d(0.6, 0.1, 0.4);  ///< B's origin at q = 0.
  Eigen::Quaterniond R0 = Eigen::Quaterniond::Identity();
  double travel = 0.3;    ///< m or rad, reached at the end of the opening.
  double rest = 0.5;      ///< s at rest before the interaction starts.
  double duration = 3.0;  ///< s of opening (smooth-step profile).
  double hold = 0.5;      ///< s at rest after.
  double rate = 30.0;     ///< Hz.
  double position_sigma = 0.005;
  double rotation_sigma = 0.02;
  bool with_rotation = true;
  std::uint64_t seed = 1;

  /// The configuration at time t.
  double Q(double t) const {
    const double x = std::clamp((t - rest) / duration, 0.0, 1.0);
    return travel * x * x * (3.0 - 2.0 * x);
  }

  /// The true pose of B in A at configuration q.
  Eigen::Isometry3d Pose(double q) const {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    if (revolute) {
      const Eigen::Matrix3d E = estimator::ExpSO3(axis * q);
      X.linear() = E * R0.toRotationMatrix();
      X.translation() = point + E * (p0 - point);
    } else {
      X.linear() = R0.toRotationMatrix();
      X.translation() = p0 + axis * q;
    }
    return X;
  }

  /// The noisy track.
  std::vector<estimator::JointMeasurement> Track() const {
    common::SplitMix64 rng(seed);
    std::vector<estimator::JointMeasurement> track;
    const int n = static_cast<int>(std::round((rest + duration + hold) * rate)) + 1;
    for (int i = 0; i < n; ++i) {
      const double t = i / rate;
      const Eigen::Isometry3d X = Pose(Q(t));
      estimator::JointMeasurement m;
      m.time = t;
      m.position_sigma = position_sigma;
      m.rotation_sigma = rotation_sigma;
      for (int k = 0; k < 3; ++k)
        m.p_AB(k) = X.translation()(k) + position_sigma * common::StandardNormal(rng);
      if (with_rotation) {
        Eigen::Vector3d w;
        for (int k = 0; k < 3; ++k) w(k) = rotation_sigma * common::StandardNormal(rng);
        m.R_AB = Eigen::Quaterniond(X.linear() * estimator::ExpSO3(w));
      }
      track.push_back(m);
    }
    return track;
  }
};

/// A drawer pulled 30 cm along a tilted axis.
inline SyntheticJoint Drawer(bool with_rotation, std::uint64_t seed = 1) {
  SyntheticJoint j;
  j.axis = Eigen::Vector3d(-0.9, 0.3, 0.1).normalized();
  j.R0 = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 0.3, 1).normalized()));
  j.travel = 0.3;
  j.with_rotation = with_rotation;
  j.seed = seed;
  return j;
}

/// A door of 0.5 m radius (handle to hinge) opened by 60 degrees about a nearly vertical axis.
inline SyntheticJoint Door(bool with_rotation, std::uint64_t seed = 2) {
  SyntheticJoint j;
  j.revolute = true;
  j.axis = Eigen::Vector3d(0.02, -0.03, 1.0).normalized();
  j.point = Eigen::Vector3d(0.8, 0.5, 0.0);
  j.p0 = j.point + Eigen::Vector3d(-0.1, -0.49, 0.4);
  j.R0 = Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ()));
  j.travel = M_PI / 3.0;
  j.with_rotation = with_rotation;
  j.seed = seed;
  return j;
}

}  // namespace ipsim::testing
