#include "common/pose.h"

#include <algorithm>
#include <cmath>

namespace ipsim::common {

Pose Pose::FromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  // URDF: fixed-axis rotations about X (roll), then Y (pitch), then Z (yaw): R = Rz * Ry * Rx.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return {R, xyz};
}

Eigen::Vector3d Pose::rpy() const {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(std::cos(pitch)) < 1e-12) {
    // Gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in roll.
    return {std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Isometry3d Pose::ToIsometry() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

Pose Pose::FromIsometry(const Eigen::Isometry3d& X) { return {X.linear(), X.translation()}; }

}  // namespace ipsim::common
