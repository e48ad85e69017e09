#include "world/soft_hand.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace ipsim::world {

std::string Validate(const SoftHandDescription& hand) { return common::ValidateFields(hand); }

std::string ValidateCommand(const HandCommand& command) {
  if (command.times.empty() || command.times.size() != command.X_WH.size())
    return "needs one pose per time, at least one";
  for (size_t i = 1; i < command.times.size(); ++i)
    if (!(command.times[i] > command.times[i - 1])) return "times must strictly increase";
  if (!command.wrist.empty()) {
    if (command.wrist.size() != command.times.size())
      return "needs one wrist impedance per pose, or none";
    for (const WristImpedance& wrist : command.wrist)
      if (!wrist.stiffness.allFinite() || !wrist.damping.allFinite())
        return "wrist impedance must be finite";
  }
  return "";
}

WristImpedance IsotropicWristImpedance(const SoftHandDescription& hand) {
  WristImpedance wrist;
  wrist.stiffness.diagonal() << Eigen::Vector3d::Constant(hand.drive_rotational_stiffness),
      Eigen::Vector3d::Constant(hand.drive_stiffness);
  wrist.damping.diagonal() << Eigen::Vector3d::Constant(hand.drive_rotational_damping),
      Eigen::Vector3d::Constant(hand.drive_damping);
  return wrist;
}

WristImpedance HandCommand::WristAt(double t, const SoftHandDescription& hand) const {
  if (wrist.empty()) return IsotropicWristImpedance(hand);
  if (t <= times.front() || times.size() == 1) return wrist.front();
  if (t >= times.back()) return wrist.back();
  const size_t i =
      static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const double s = (t - times[i]) / (times[i + 1] - times[i]);
  WristImpedance at;
  at.stiffness = (1.0 - s) * wrist[i].stiffness + s * wrist[i + 1].stiffness;
  at.damping = (1.0 - s) * wrist[i].damping + s * wrist[i + 1].damping;
  return at;
}

std::vector<common::Pose> HandCommand::PosesFrom(double from, double interval) const {
  std::vector<common::Pose> poses;
  const double end = times.back();
  for (double t = std::min(from, end);; t = std::min(t + interval, end)) {
    common::Pose X_WH_t;
    Eigen::Vector3d w, v;
    At(t, &X_WH_t, &w, &v);
    poses.push_back(X_WH_t);
    if (t >= end) return poses;
  }
}

void HandCommand::At(double t, common::Pose* X_WH_t, Eigen::Vector3d* w_WH,
                     Eigen::Vector3d* v_WH) const {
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
