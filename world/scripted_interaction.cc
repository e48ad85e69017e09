#include "world/scripted_interaction.h"

#include <algorithm>
#include <cmath>

namespace ipsim::world {
namespace {

/// The index i of the segment [times[i], times[i+1]] holding t, for t inside the knots.
size_t Segment(const std::vector<double>& times, double t) {
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  return static_cast<size_t>(std::max<std::ptrdiff_t>(0, (upper - times.begin()) - 1));
}

std::string ValidateTimes(const std::vector<double>& times, size_t values, const std::string& key) {
  if (times.empty()) return key + ": needs at least one knot";
  if (times.size() != values) return key + ": as many times as values are needed";
  for (size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) return key + ": times must be finite";
    if (i > 0 && !(times[i] > times[i - 1])) return key + ": times must strictly increase";
  }
  return "";
}

}  // namespace

double Profile::operator()(double t) const {
  if (times.empty()) return 0.0;
  if (t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  const size_t i = Segment(times, t);
  const double s = (t - times[i]) / (times[i + 1] - times[i]);
  return values[i] + s * (values[i + 1] - values[i]);
}

void PulledSpring::Anchor(double t, Eigen::Vector3d* p_WA_t, Eigen::Vector3d* v_WA_t) const {
  if (t <= times.front() || t >= times.back() || times.size() == 1) {
    *p_WA_t = t <= times.front() ? p_WA.front() : p_WA.back();
    v_WA_t->setZero();
    return;
  }
  const size_t i = Segment(times, t);
  const double dt = times[i + 1] - times[i];
  const double s = (t - times[i]) / dt;
  *p_WA_t = p_WA[i] + s * (p_WA[i + 1] - p_WA[i]);
  *v_WA_t = (p_WA[i + 1] - p_WA[i]) / dt;
}

const std::string& InteractionLink(const Interaction& interaction) {
  return std::visit([](const auto& i) -> const std::string& { return i.link; }, interaction);
}

const Eigen::Vector3d& InteractionPoint(const Interaction& interaction) {
  return std::visit([](const auto& i) -> const Eigen::Vector3d& { return i.p_LoP_L; }, interaction);
}

Eigen::Vector3d InteractionForce(const Interaction& interaction, double t,
                                 const Eigen::Vector3d& p_WP, const Eigen::Vector3d& v_WP) {
  if (const auto* force = std::get_if<PointForce>(&interaction))
    return force->magnitude(t) * force->direction_W;
  const auto& spring = std::get<PulledSpring>(interaction);
  Eigen::Vector3d p_WA, v_WA;
  spring.Anchor(t, &p_WA, &v_WA);
  Eigen::Vector3d f_W = spring.stiffness * (p_WA - p_WP) + spring.damping * (v_WA - v_WP);
  const double norm = f_W.norm();
  if (norm > spring.max_force) f_W *= spring.max_force / norm;
  return f_W;
}

std::string Validate(const Interaction& interaction) {
  if (InteractionLink(interaction).empty()) return "link: must name a link";
  if (!InteractionPoint(interaction).allFinite()) return "point: not finite";
  if (const auto* force = std::get_if<PointForce>(&interaction)) {
    if (!force->direction_W.allFinite() || std::abs(force->direction_W.norm() - 1.0) > 1e-9)
      return "direction: must be a unit vector";
    if (std::string error =
            ValidateTimes(force->magnitude.times, force->magnitude.values.size(), "profile");
        !error.empty())
      return error;
    for (double value : force->magnitude.values)
      if (!std::isfinite(value)) return "profile.values: must be finite";
    return "";
  }
  const auto& spring = std::get<PulledSpring>(interaction);
  if (!(spring.stiffness > 0.0) || !std::isfinite(spring.stiffness))
    return "stiffness: must be positive";
  if (!(spring.damping >= 0.0) || !std::isfinite(spring.damping))
    return "damping: must not be negative";
  if (!(spring.max_force > 0.0)) return "max_force: must be positive";
  if (std::string error = ValidateTimes(spring.times, spring.p_WA.size(), "path"); !error.empty())
    return error;
  for (const Eigen::Vector3d& p : spring.p_WA)
    if (!p.allFinite()) return "path: waypoints must be finite";
  return "";
}

}  // namespace ipsim::world
