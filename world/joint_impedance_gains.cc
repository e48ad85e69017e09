#include "world/joint_impedance_gains.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace ipsim::world {

std::string Validate(const JointImpedanceGains& gains, int num_joints) {
  const auto check = [num_joints](const Eigen::VectorXd& v, const char* name, bool zero_ok,
                                  bool infinite_ok) -> std::string {
    if (v.size() != num_joints)
      return std::string(name) + ": has " + std::to_string(v.size()) + " entries, expected " +
             std::to_string(num_joints);
    for (int i = 0; i < v.size(); ++i) {
      const std::string where = std::string(name) + "[" + std::to_string(i) + "]: ";
      if (std::isnan(v[i]) || (std::isinf(v[i]) && !infinite_ok)) return where + "not finite";
      if (v[i] < 0.0 || (v[i] == 0.0 && !zero_ok))
        return where + (zero_ok ? "negative (" : "not positive (") + std::to_string(v[i]) + ")";
    }
    return "";
  };
  if (std::string e = check(gains.stiffness, "stiffness", true, false); !e.empty()) return e;
  if (std::string e = check(gains.damping, "damping", true, false); !e.empty()) return e;
  if (std::string e = check(gains.torque_limit, "torque_limit", false, true); !e.empty()) return e;
  if (!(gains.period > 0.0) || !std::isfinite(gains.period)) return "period: must be positive";
  return "";
}

JointImpedanceGains DefaultArmGains(const Eigen::MatrixXd& M, double omega, double period) {
  const Eigen::MatrixXd M_inverse = M.inverse();
  const int n = static_cast<int>(M.rows());
  JointImpedanceGains gains;
  gains.period = period;
  gains.stiffness.resize(n);
  gains.damping.resize(n);
  gains.torque_limit = Eigen::VectorXd::Constant(n, 60.0);
  for (int i = 0; i < n; ++i) {
    // The inertia a joint moves while the others are free: the conservative one for the
    // stability of the held damping (see JointImpedanceController::MassMatrix()).
    const double inertia = 1.0 / M_inverse(i, i);
    const double w = std::min(omega, 0.25 / period);  // D period / inertia <= 0.5.
    gains.stiffness[i] = inertia * w * w;
    gains.damping[i] = 2.0 * inertia * w;
  }
  return gains;
}

}  // namespace ipsim::world
