#pragma once

/// @file
/// Scripted interactions that stand in for the paper's initial human demonstration: a force
/// pushing or pulling at a point of a link, or a spring pulled along a path.

#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace ipsim::world {

/// A piecewise-linear function of time through knots (times[i], values[i]), constant before the
/// first knot and after the last. Times strictly increase.
struct Profile {
  std::vector<double> times;
  std::vector<double> values;

  /// The value at time `t`.
  double operator()(double t) const;
};

/// A force of magnitude `magnitude(t)` (N) along the fixed world direction `direction_W`, applied
/// at the point P of link `link` (p_LoP_L in the link frame).
struct PointForce {
  std::string link;
  Eigen::Vector3d p_LoP_L = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitX();  ///< Unit vector.
  Profile magnitude;
};

/// A linear spring-damper between point P of link `link` and an anchor A that moves along a
/// piecewise-linear path p_WA(t) through waypoints; like a hand pulling through a compliant
/// wrist. The spring has zero rest length; its force is capped at `max_force`.
struct PulledSpring {
  std::string link;
  Eigen::Vector3d p_LoP_L = Eigen::Vector3d::Zero();
  double stiffness = 500.0;           ///< N/m.
  double damping = 10.0;              ///< N s/m, on the relative velocity.
  double max_force = 1e9;             ///< N.
  std::vector<double> times;          ///< Waypoint times, strictly increasing.
  std::vector<Eigen::Vector3d> p_WA;  ///< Waypoints of the anchor in the world, metres.

  /// The anchor's position and velocity at time t.
  void Anchor(double t, Eigen::Vector3d* p_WA_t, Eigen::Vector3d* v_WA_t) const;
};

/// One scripted interaction.
using Interaction = std::variant<PointForce, PulledSpring>;

/// The name of the link an interaction acts on.
const std::string& InteractionLink(const Interaction& interaction);

/// The point of that link the interaction acts on, in the link frame.
const Eigen::Vector3d& InteractionPoint(const Interaction& interaction);

/// The force (world frame, N) that `interaction` applies at time t to its point P, which is at
/// p_WP moving with v_WP.
Eigen::Vector3d InteractionForce(const Interaction& interaction, double t,
                                 const Eigen::Vector3d& p_WP, const Eigen::Vector3d& v_WP);

/// Checks an interaction's parameters; returns an empty string or a message with the key path
/// relative to the interaction (e.g. "profile.times: must strictly increase").
std::string Validate(const Interaction& interaction);

}  // namespace ipsim::world
