#include "common/joint.h"

#include <cmath>

#include <Eigen/Geometry>

namespace ipsim::common {

const char* ToString(JointType type) {
  switch (type) {
    case JointType::kRigid:
      return "rigid";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kRevolute:
      return "revolute";
    case JointType::kDisconnected:
      return "disconnected";
  }
  return "unknown";
}

std::optional<JointType> ParseJointType(std::string_view name) {
  for (JointType type :
       {JointType::kRigid, JointType::kPrismatic, JointType::kRevolute, JointType::kDisconnected})
    if (name == ToString(type)) return type;
  return std::nullopt;
}

Pose JointMotion(const JointModel& joint, double dq) {
  Pose X;
  if (joint.type == JointType::kPrismatic) {
    X.p = joint.axis_W * dq;
  } else if (joint.type == JointType::kRevolute) {
    X.R = Eigen::AngleAxisd(dq, joint.axis_W).toRotationMatrix();
    X.p = joint.point_W - X.R * joint.point_W;
  }
  return X;
}

double JointDisplacement(const JointModel& joint, const Pose& X, const Eigen::Vector3d& p_W) {
  if (joint.type == JointType::kPrismatic) return (X.R * p_W + X.p - p_W).dot(joint.axis_W);
  if (joint.type == JointType::kRevolute) {
    // The angle of the rotation's swing-twist twist about the axis.
    const Eigen::Quaterniond rotation(X.R);
    const double along = rotation.vec().dot(joint.axis_W);
    double angle = 2.0 * std::atan2(along, rotation.w());
    if (angle > M_PI) angle -= 2.0 * M_PI;
    if (angle < -M_PI) angle += 2.0 * M_PI;
    return angle;
  }
  return 0.0;
}

}  // namespace ipsim::common
