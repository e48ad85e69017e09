#include "world/soft_hand.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace ipsim::world {

std::string Validate(const SoftHandDescription& hand) {
  if (!hand.palm_size.allFinite() || hand.palm_size.minCoeff() <= 0.0)
    return "palm_size: every edge must be positive";
  if (!(hand.palm_mass > 0.0)) return "palm_mass: must be positive";
  if (hand.fingers < 1) return "fingers: at least one";
  if (hand.segments < 1) return "segments: at least one";
  if (!(hand.segment_length > 0.0 && hand.segment_radius > 0.0 && hand.segment_mass > 0.0))
    return "segment_length, segment_radius, segment_mass: must be positive";
  if (!(hand.joint_stiffness > 0.0) || !(hand.joint_damping >= 0.0))
    return "joint_stiffness must be positive and joint_damping not negative";
  if (!(hand.joint_lower < hand.joint_upper)) return "joint_lower: must lie below joint_upper";
  if (!(hand.contact_stiffness > 0.0) || !(hand.contact_dissipation >= 0.0) ||
      !(hand.contact_friction >= 0.0) || !(hand.friction_transition_velocity > 0.0))
    return "contact parameters: stiffness and transition velocity positive, others not negative";
  if (!(hand.drive_stiffness > 0.0) || !(hand.drive_rotational_stiffness > 0.0) ||
      !(hand.drive_damping >= 0.0) || !(hand.drive_rotational_damping >= 0.0))
    return "drive: stiffnesses positive, dampings not negative";
  return "";
}

void HandCommand::At(double t, common::Pose* X_WH_t, Eigen::Vector3d* w_WH, Eigen::Vector3d* v_WH) const {
  w_WH->setZero();
  v_WH->setZero();
  if (t <= times.front() || times.size() == 1) {
    *X_WH_t = X_WH.front();
    return;
  }
  if (t >= times.back()) {
    *X_WH_t = X_WH.back();
    return;
  }
  const size_t i =
      static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const double dt = times[i + 1] - times[i];
  const double s = (t - times[i]) / dt;
  const common::Pose& A = X_WH[i];
  const common::Pose& B = X_WH[i + 1];
  const Eigen::Quaterniond qa(A.R), qb(B.R);
  X_WH_t->R = qa.slerp(s, qb).toRotationMatrix();
  X_WH_t->p = A.p + s * (B.p - A.p);
  *v_WH = (B.p - A.p) / dt;
  const Eigen::AngleAxisd delta(B.R * A.R.transpose());
  *w_WH = delta.axis() * (delta.angle() / dt);
}

}  // namespace ipsim::world
