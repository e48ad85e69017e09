#include "world/soft_hand_physics.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace ipsim::world {
namespace {

/// A range stop an order of magnitude above the bending spring keeps the pseudo-joints in the
/// range a PneuFlex finger bends through.
double StopStiffness(const SoftHandDescription& hand) { return 20.0 * hand.joint_stiffness; }

}  // namespace

Inertial PalmInertial(const SoftHandDescription& hand) {
  Inertial palm;
  palm.mass = hand.palm_mass;
  palm.p_LoLcm_L = Eigen::Vector3d(0.0, 0.0, -hand.palm_size.z() / 2.0);
  const Eigen::Vector3d s2 = hand.palm_size.cwiseProduct(hand.palm_size);
  palm.I_Lcm_L =
      (hand.palm_mass / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()))
          .asDiagonal();
  return palm;
}

Inertial HandInertialStraight(const SoftHandDescription& hand) {
  const Inertial palm = PalmInertial(hand);
  const std::vector<FingerChain> chains = FingerChains(hand);
  const std::vector<Eigen::Vector3d> p_HSo = StraightSegmentOrigins(hand);
  // Per segment, in StraightSegmentOrigins() order.
  std::vector<Inertial> segments;
  for (const FingerChain& chain : chains)
    for (int s = 0; s < hand.segments; ++s) segments.push_back(SegmentInertial(hand, chain));
  double mass = palm.mass;
  Eigen::Vector3d moment = palm.mass * palm.p_LoLcm_L;
  for (size_t i = 0; i < segments.size(); ++i) {
    mass += segments[i].mass;
    moment += segments[i].mass * (p_HSo[i] + segments[i].p_LoLcm_L);
  }
  Inertial whole;
  whole.mass = mass;
  whole.p_LoLcm_L = moment / mass;
  // The rotational inertia is not needed by its users; a point-mass sum keeps it honest.
  whole.I_Lcm_L.setZero();
  auto add = [&](double m, const Eigen::Vector3d& p, const Eigen::Matrix3d& I) {
    const Eigen::Vector3d d = p - whole.p_LoLcm_L;
    whole.I_Lcm_L += I + m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  add(palm.mass, palm.p_LoLcm_L, palm.I_Lcm_L);
  for (size_t i = 0; i < segments.size(); ++i)
    add(segments[i].mass, p_HSo[i] + segments[i].p_LoLcm_L, segments[i].I_Lcm_L);
  return whole;
}

std::vector<Eigen::Vector3d> StraightSegmentOrigins(const SoftHandDescription& hand) {
  std::vector<Eigen::Vector3d> origins;
  for (const FingerChain& chain : FingerChains(hand)) {
    Eigen::Vector3d p_HSo = Eigen::Vector3d::Zero();
    for (int s = 0; s < hand.segments; ++s) {
      p_HSo += SegmentJointLocation(hand, chain, s);
      origins.push_back(p_HSo);
    }
  }
  return origins;
}

std::vector<FingerChain> FingerChains(const SoftHandDescription& hand) {
  std::vector<FingerChain> chains;
  for (int f = 0; f < hand.fingers; ++f)
    chains.push_back({(f - (hand.fingers - 1) / 2.0) * hand.finger_spacing, 1.0});
  chains.push_back({0.0, -1.0});
  return chains;
}

Inertial SegmentInertial(const SoftHandDescription& hand, const FingerChain& chain) {
  // A capsule along the segment's y, approximated as a solid cylinder.
  const double m = hand.segment_mass, length = hand.segment_length, r = hand.segment_radius;
  Inertial inertial;
  inertial.mass = m;
  inertial.p_LoLcm_L = Eigen::Vector3d(0.0, chain.sign * length / 2.0, 0.0);
  const double transverse = m * (3.0 * r * r + length * length) / 12.0;
  inertial.I_Lcm_L = Eigen::Vector3d(transverse, m * r * r / 2.0, transverse).asDiagonal();
  return inertial;
}

Eigen::Vector3d SegmentJointLocation(const SoftHandDescription& hand, const FingerChain& chain,
                                     int index) {
  if (index == 0) return Eigen::Vector3d(chain.x, chain.sign * hand.palm_size.y() / 2.0, 0.0);
  return Eigen::Vector3d(0.0, chain.sign * hand.segment_length, 0.0);
}

double FingerJointTorque(const SoftHandDescription& hand, double pressure, double q, double u) {
  const double actuation = hand.full_pressure_torque * std::clamp(pressure, 0.0, 1.0);
  double tau = actuation - hand.joint_stiffness * q - hand.joint_damping * u;
  const double stop = StopStiffness(hand);
  if (q > hand.joint_upper) tau -= stop * (q - hand.joint_upper) * std::max(0.0, 1.0 + u);
  if (q < hand.joint_lower) tau += stop * (hand.joint_lower - q) * std::max(0.0, 1.0 - u);
  return tau;
}

void FingerJointTorqueDerivatives(const SoftHandDescription& hand, double q, double u,
                                  double* dtau_dq, double* dtau_du) {
  *dtau_dq = -hand.joint_stiffness;
  *dtau_du = -hand.joint_damping;
  const double stop = StopStiffness(hand);
  if (q > hand.joint_upper && 1.0 + u > 0.0) {
    *dtau_dq -= stop * (1.0 + u);
    *dtau_du -= stop * (q - hand.joint_upper);
  }
  if (q < hand.joint_lower && 1.0 - u > 0.0) {
    *dtau_dq -= stop * (1.0 - u);
    *dtau_du -= stop * (hand.joint_lower - q);
  }
}

Eigen::Vector3d ContactForceOnHand(const SoftHandDescription& hand, double depth,
                                   const Eigen::Vector3d& n_W, const Eigen::Vector3d& v_rel_W) {
  if (!(depth > 0.0)) return Eigen::Vector3d::Zero();
  const double separation_rate = v_rel_W.dot(n_W);
  const double normal = hand.contact_stiffness * depth * std::sqrt(depth) *
                        (1.0 - 1.5 * hand.contact_dissipation * separation_rate);
  if (normal <= 0.0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d v_tangent = v_rel_W - separation_rate * n_W;
  const double vt = hand.friction_transition_velocity;
  return normal * n_W -
         hand.contact_friction * normal * v_tangent / std::sqrt(v_tangent.squaredNorm() + vt * vt);
}

Eigen::Matrix3d ContactForceOnHandJacobian(const SoftHandDescription& hand, double depth0, double h,
                                           const Eigen::Vector3d& n, const Eigen::Vector3d& v_rel) {
  const double vn = v_rel.dot(n);
  const double depth = depth0 - h * vn;
  if (!(depth > 0.0)) return Eigen::Matrix3d::Zero();
  const double c = 1.5 * hand.contact_dissipation;
  const double k = hand.contact_stiffness;
  const double normal = k * depth * std::sqrt(depth) * (1.0 - c * vn);
  if (normal <= 0.0) return Eigen::Matrix3d::Zero();
  // The depth shrinks with vn (implicit) and the dissipation grows with it.
  const double dnormal_dvn =
      k * (1.5 * std::sqrt(depth) * (-h) * (1.0 - c * vn) - depth * std::sqrt(depth) * c);
  const Eigen::Vector3d vt = v_rel - vn * n;
  const double eps = hand.friction_transition_velocity;
  const double s = std::sqrt(vt.squaredNorm() + eps * eps);
  const Eigen::Vector3d g = vt / s;
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
  const double mu = hand.contact_friction;
  return (n - mu * g) * (dnormal_dvn * n.transpose()) -
         mu * normal * (P / s - vt * vt.transpose() / (s * s * s));
}

void WristWrench(const WristImpedance& wrist, const common::Pose& X_WT, const Eigen::Vector3d& w_WT,
                 const Eigen::Vector3d& v_WT, const common::Pose& X_WP, const Eigen::Vector3d& w_WP,
                 const Eigen::Vector3d& v_WP, Eigen::Vector3d* torque_W, Eigen::Vector3d* force_W) {
  const Eigen::AngleAxisd error(X_WT.R * X_WP.R.transpose());
  Eigen::Matrix<double, 6, 1> e, de;
  e << error.angle() * error.axis(), X_WT.p - X_WP.p;
  de << w_WT - w_WP, v_WT - v_WP;
  const Eigen::Matrix<double, 6, 1> wrench = wrist.stiffness * e + wrist.damping * de;
  *torque_W = wrench.head<3>();
  *force_W = wrench.tail<3>();
}

bool HandContactShape::Meets(const ContactShape& object) const {
  if (!ContactSupported(shape, object)) return false;
  return !only_boxes_and_meshes || object.kind == ContactShape::Kind::kBox ||
         object.kind == ContactShape::Kind::kMesh ||
         object.kind == ContactShape::Kind::kDistanceGrid;
}

std::vector<HandContactShape> HandContactShapes(const SoftHandDescription& hand) {
  std::vector<HandContactShape> shapes;
  ContactShape palm_box;
  palm_box.kind = ContactShape::Kind::kBox;
  palm_box.half_extents = hand.palm_size / 2.0;
  palm_box.X_BS.p = Eigen::Vector3d(0.0, 0.0, -hand.palm_size.z() / 2.0);
  shapes.push_back({0, palm_box, false});
  const Eigen::Matrix3d R_BS =
      Eigen::AngleAxisd(-M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();  // z -> y
  // The rounded palm: capsules along y_H of the palm's half thickness, spaced across x_H so that
  // the dip of the contact face between two of them stays under 2 mm.
  const double r = hand.palm_size.z() / 2.0;
  const double span_x = std::max(0.0, hand.palm_size.x() - 2.0 * r);
  const double max_spacing = 2.0 * std::sqrt(r * r - (r - 0.002) * (r - 0.002));
  const int rows = 1 + static_cast<int>(std::ceil(span_x / max_spacing - 1e-9));
  for (int i = 0; i < rows; ++i) {
    ContactShape capsule;
    capsule.kind = ContactShape::Kind::kCapsule;
    capsule.radius = r;
    capsule.half_length = std::max(0.0, hand.palm_size.y() / 2.0 - r);
    const double x = rows == 1 ? 0.0 : -span_x / 2.0 + span_x * i / (rows - 1);
    capsule.X_BS = common::Pose{R_BS, Eigen::Vector3d(x, 0.0, -r)};
    shapes.push_back({0, capsule, true});
  }
  int body = 1;
  for (const FingerChain& chain : FingerChains(hand)) {
    for (int s = 0; s < hand.segments; ++s, ++body) {
      ContactShape capsule;
      capsule.kind = ContactShape::Kind::kCapsule;
      capsule.radius = hand.segment_radius;
      capsule.half_length = std::max(0.0, hand.segment_length / 2.0 - hand.segment_radius / 2.0);
      capsule.X_BS =
          common::Pose{R_BS, Eigen::Vector3d(0.0, chain.sign * hand.segment_length / 2.0, 0.0)};
      shapes.push_back({body, capsule, false});
    }
  }
  return shapes;
}

std::optional<ContactPoint> FindHandContact(const HandContactShape& hand, const common::Pose& X_WS,
                                            const ContactShape& object, const common::Pose& X_WO) {
  if (!hand.Meets(object)) return std::nullopt;
  const double reach = hand.shape.BoundingRadius() + object.BoundingRadius();
  if ((X_WS.p - X_WO.p).squaredNorm() > reach * reach) return std::nullopt;
  return FindContact(hand.shape, X_WS, object, X_WO);
}

}  // namespace ipsim::world
