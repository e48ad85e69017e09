#include "world/simbody_hand.h"

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "world/contact_geometry.h"
#include "world/simbody_conversions.h"

namespace ipsim::world {
namespace {

/// The hand's bodies in a Simbody system.
struct HandBodies {
  SimTK::MobilizedBody palm;
  std::vector<SimTK::MobilizedBody> segments;  ///< Every finger and thumb segment.
};

Inertial CapsuleAlongY(double mass, double length, double radius, double sign) {
  Inertial inertial;
  inertial.mass = mass;
  inertial.p_LoLcm_L = Eigen::Vector3d(0.0, sign * length / 2.0, 0.0);
  const double transverse = mass * (3.0 * radius * radius + length * length) / 12.0;
  inertial.I_Lcm_L =
      Eigen::Vector3d(transverse, mass * radius * radius / 2.0, transverse).asDiagonal();
  return inertial;
}

/// Adds the palm (free or welded to `parent`) and the finger chains.
HandBodies AddHand(const SoftHandDescription& hand, SimTK::MobilizedBody& parent,
                   const common::Pose& X_PF, bool free_palm) {
  HandBodies bodies;
  Inertial palm;
  palm.mass = hand.palm_mass;
  palm.p_LoLcm_L = Eigen::Vector3d(0.0, 0.0, -hand.palm_size.z() / 2.0);
  const Eigen::Vector3d s2 = hand.palm_size.cwiseProduct(hand.palm_size);
  palm.I_Lcm_L =
      (hand.palm_mass / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y()))
          .asDiagonal();
  if (free_palm)
    bodies.palm =
        SimTK::MobilizedBody::Free(parent, ToTransform(X_PF), ToBody(palm), SimTK::Transform());
  else
    bodies.palm =
        SimTK::MobilizedBody::Weld(parent, ToTransform(X_PF), ToBody(palm), SimTK::Transform());

  // Fingers on the +y edge bend about +x, the thumb on the -y edge about -x: positive joint
  // angles curl both towards +z, in front of the palm.
  struct Chain {
    double x;
    double sign;  // +1 finger, -1 thumb.
  };
  std::vector<Chain> chains;
  for (int f = 0; f < hand.fingers; ++f)
    chains.push_back({(f - (hand.fingers - 1) / 2.0) * hand.finger_spacing, 1.0});
  chains.push_back({0.0, -1.0});
  for (const Chain& chain : chains) {
    const Eigen::Matrix3d R_HF =
        Eigen::AngleAxisd(chain.sign * M_PI / 2.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const SimTK::Body::Rigid body = ToBody(
        CapsuleAlongY(hand.segment_mass, hand.segment_length, hand.segment_radius, chain.sign));
    SimTK::MobilizedBody parent = bodies.palm;
    Eigen::Vector3d p_parent(chain.x, chain.sign * hand.palm_size.y() / 2.0, 0.0);
    for (int s = 0; s < hand.segments; ++s) {
      SimTK::MobilizedBody::Pin segment(parent, ToTransform(common::Pose{R_HF, p_parent}), body,
                                        ToTransform(common::Pose{R_HF, Eigen::Vector3d::Zero()}));
      bodies.segments.push_back(segment);
      parent = segment;
      p_parent = Eigen::Vector3d(0.0, chain.sign * hand.segment_length, 0.0);
    }
  }
  return bodies;
}

/// The finger pseudo-joints: bending spring, damper, range stop and the pneumatic actuation (the
/// same bending torque, proportional to pressure, at every joint). One force element for all
/// joints instead of four Simbody elements per joint keeps the per-realization overhead low.
class FingerJoints : public SimTK::Force::Custom::Implementation {
 public:
  FingerJoints(std::vector<SimTK::MobilizedBody> segments, SimbodyHand::PressureSource pressure,
               const SoftHandDescription& hand)
      : segments_(std::move(segments)), pressure_(std::move(pressure)), hand_(hand) {}

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobility_forces) const override {
    const double actuation = hand_.full_pressure_torque * std::clamp(pressure_(state), 0.0, 1.0);
    // A stiff stop an order of magnitude above the bending spring keeps the pseudo-joints in the
    // range a PneuFlex finger bends through.
    const double stop_stiffness = 20.0 * hand_.joint_stiffness;
    for (const SimTK::MobilizedBody& segment : segments_) {
      const double q = segment.getOneQ(state, SimTK::MobilizerQIndex(0));
      const double u = segment.getOneU(state, SimTK::MobilizerUIndex(0));
      double tau = actuation - hand_.joint_stiffness * q - hand_.joint_damping * u;
      // Hunt-Crossley stop (dissipation 1 s/rad) that never pulls.
      if (q > hand_.joint_upper)
        tau -= stop_stiffness * (q - hand_.joint_upper) * std::max(0.0, 1.0 + u);
      if (q < hand_.joint_lower)
        tau += stop_stiffness * (hand_.joint_lower - q) * std::max(0.0, 1.0 - u);
      segment.applyOneMobilityForce(state, SimTK::MobilizerUIndex(0), tau, mobility_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  std::vector<SimTK::MobilizedBody> segments_;
  SimbodyHand::PressureSource pressure_;
  SoftHandDescription hand_;
};

}  // namespace

/// One contact primitive fixed to a body.
struct SimbodyHand::BodyShape {
  SimTK::MobilizedBody body;
  ContactShape shape;
};

/// Compliant contact between the hand's primitives and the object's: Hertz normal force with
/// Hunt-Crossley dissipation and Coulomb friction regularized below a transition velocity. The
/// hand never touches itself (no hand-hand pairs).
class SimbodyHand::Contact : public SimTK::Force::Custom::Implementation {
 public:
  Contact(std::vector<SimbodyHand::BodyShape> hand, std::vector<SimbodyHand::BodyShape> object,
          const SoftHandDescription& params)
      : hand_(std::move(hand)), object_(std::move(object)), params_(params) {
    for (size_t a = 0; a < hand_.size(); ++a)
      for (size_t b = 0; b < object_.size(); ++b)
        if (ContactSupported(hand_[a].shape, object_[b].shape))
          pairs_.emplace_back(a, b,
                              hand_[a].shape.BoundingRadius() + object_[b].shape.BoundingRadius());
  }

  /// The number of touching pairs at `state`.
  int CountContacts(const SimTK::State& state) const {
    int count = 0;
    ForEachContact(state, [&](size_t, size_t, const ContactPoint&) { ++count; });
    return count;
  }

  /// The deepest penetration at `state`.
  double DeepestPenetration(const SimTK::State& state) const {
    double deepest = 0.0;
    ForEachContact(state, [&](size_t, size_t, const ContactPoint& contact) {
      deepest = std::max(deepest, contact.depth);
    });
    return deepest;
  }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    ForEachContact(state, [&](size_t a, size_t b, const ContactPoint& contact) {
      const SimTK::MobilizedBody& body_a = hand_[a].body;
      const SimTK::MobilizedBody& body_b = object_[b].body;
      const Eigen::Vector3d v_rel =
          StationVelocity(state, body_a, contact.p_W) - StationVelocity(state, body_b, contact.p_W);
      const double separation_rate = v_rel.dot(contact.n_W);
      double normal = params_.contact_stiffness * contact.depth * std::sqrt(contact.depth) *
                      (1.0 - 1.5 * params_.contact_dissipation * separation_rate);
      if (normal <= 0.0) return;
      const Eigen::Vector3d v_tangent = v_rel - separation_rate * contact.n_W;
      const double vt = params_.friction_transition_velocity;
      const Eigen::Vector3d friction = -params_.contact_friction * normal * v_tangent /
                                       std::sqrt(v_tangent.squaredNorm() + vt * vt);
      const Eigen::Vector3d f_A = normal * contact.n_W + friction;
      Apply(state, body_a, contact.p_W, f_A, body_forces);
      Apply(state, body_b, contact.p_W, -f_A, body_forces);
    });
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  template <typename Visit>
  void ForEachContact(const SimTK::State& state, Visit visit) const {
    // Shape poses once per evaluation; most pairs are then rejected by bounding spheres.
    std::vector<common::Pose>& hand_poses = hand_poses_;
    std::vector<common::Pose>& object_poses = object_poses_;
    hand_poses.resize(hand_.size());
    object_poses.resize(object_.size());
    for (size_t a = 0; a < hand_.size(); ++a)
      hand_poses[a] = ToPose(hand_[a].body.getBodyTransform(state)) * hand_[a].shape.X_BS;
    for (size_t b = 0; b < object_.size(); ++b)
      object_poses[b] = ToPose(object_[b].body.getBodyTransform(state)) * object_[b].shape.X_BS;
    for (const auto& [a, b, reach] : pairs_) {
      if ((hand_poses[a].p - object_poses[b].p).squaredNorm() > reach * reach) continue;
      const std::optional<ContactPoint> contact =
          FindContact(hand_[a].shape, hand_poses[a], object_[b].shape, object_poses[b]);
      if (contact) visit(a, b, *contact);
    }
  }

  static Eigen::Vector3d StationVelocity(const SimTK::State& state,
                                         const SimTK::MobilizedBody& body,
                                         const Eigen::Vector3d& p_W) {
    const SimTK::SpatialVec& V = body.getBodyVelocity(state);
    const Eigen::Vector3d r = p_W - ToEigen(body.getBodyOriginLocation(state));
    return ToEigen(V[1]) + ToEigen(V[0]).cross(r);
  }

  static void Apply(const SimTK::State& state, const SimTK::MobilizedBody& body,
                    const Eigen::Vector3d& p_W, const Eigen::Vector3d& f_W,
                    SimTK::Vector_<SimTK::SpatialVec>& body_forces) {
    const Eigen::Vector3d r = p_W - ToEigen(body.getBodyOriginLocation(state));
    body_forces[body.getMobilizedBodyIndex()] +=
        SimTK::SpatialVec(ToVec3(r.cross(f_W)), ToVec3(f_W));
  }

  std::vector<SimbodyHand::BodyShape> hand_;
  std::vector<SimbodyHand::BodyShape> object_;
  std::vector<std::tuple<size_t, size_t, double>> pairs_;  // Hand shape, object shape, reach.
  SoftHandDescription params_;
  // Scratch space reused across evaluations (one simulation runs on one thread).
  mutable std::vector<common::Pose> hand_poses_, object_poses_;
};

namespace {

/// The hand's contact primitives: the palm as a box (against the object's round shapes) and as
/// spheres at its contact face's corners (against its boxes), and a capsule per segment.
std::vector<SimbodyHand::BodyShape> HandShapes(const HandBodies& bodies,
                                               const SoftHandDescription& hand) {
  std::vector<SimbodyHand::BodyShape> shapes;
  ContactShape palm_box;
  palm_box.kind = ContactShape::Kind::kBox;
  palm_box.half_extents = hand.palm_size / 2.0;
  palm_box.X_BS.p = Eigen::Vector3d(0.0, 0.0, -hand.palm_size.z() / 2.0);
  shapes.push_back({bodies.palm, palm_box});
  const double r = hand.palm_size.z() / 3.0;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      ContactShape corner;
      corner.kind = ContactShape::Kind::kSphere;
      corner.radius = r;
      corner.X_BS.p = Eigen::Vector3d(sx * (hand.palm_size.x() / 2.0 - r),
                                      sy * (hand.palm_size.y() / 2.0 - r), -r);
      shapes.push_back({bodies.palm, corner});
    }
  }
  const Eigen::Matrix3d R_BS =
      Eigen::AngleAxisd(-M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();  // z -> y
  const int per_chain = hand.segments;
  for (size_t i = 0; i < bodies.segments.size(); ++i) {
    const bool thumb = static_cast<int>(i) >= hand.fingers * per_chain;
    ContactShape capsule;
    capsule.kind = ContactShape::Kind::kCapsule;
    capsule.radius = hand.segment_radius;
    capsule.half_length = std::max(0.0, hand.segment_length / 2.0 - hand.segment_radius / 2.0);
    capsule.X_BS = common::Pose{
        R_BS, Eigen::Vector3d(0.0, (thumb ? -1.0 : 1.0) * hand.segment_length / 2.0, 0.0)};
    shapes.push_back({bodies.segments[i], capsule});
  }
  return shapes;
}

}  // namespace

SimbodyHand::SimbodyHand(SimTK::GeneralForceSubsystem& forces, const SoftHandDescription& hand,
                         SimTK::MobilizedBody& parent, const common::Pose& X_PF, bool free_palm,
                         PressureSource pressure)
    : hand_(hand) {
  if (std::string error = Validate(hand); !error.empty())
    throw std::invalid_argument("hand." + error);
  const HandBodies bodies = AddHand(hand, parent, X_PF, free_palm);
  palm_ = bodies.palm;
  segments_ = bodies.segments;
  SimTK::Force::Custom(forces, new FingerJoints(segments_, std::move(pressure), hand));
}

void SimbodyHand::AddContactWith(SimTK::GeneralForceSubsystem& forces,
                                 const SimbodyObject& object) {
  std::vector<SimbodyHand::BodyShape> object_shapes;
  for (size_t l = 0; l < object.object().links.size(); ++l)
    for (const ContactShape& shape : ContactShapesOf(object.object().links[l]))
      object_shapes.push_back({object.LinkBody(static_cast<int>(l)), shape});
  HandBodies bodies{palm_, segments_};
  auto* contact = new Contact(HandShapes(bodies, hand_), object_shapes, hand_);
  SimTK::Force::Custom(forces, contact);  // The force subsystem owns the element.
  contact_ = contact;
}

int SimbodyHand::CountContacts(const SimTK::State& state) const {
  return contact_ ? contact_->CountContacts(state) : 0;
}

double SimbodyHand::DeepestPenetration(const SimTK::State& state) const {
  return contact_ ? contact_->DeepestPenetration(state) : 0.0;
}

std::vector<double> SimbodyHand::FingerAngles(const SimTK::State& state) const {
  std::vector<double> angles;
  for (const SimTK::MobilizedBody& segment : segments_)
    angles.push_back(segment.getOneQ(state, SimTK::MobilizerQIndex(0)));
  return angles;
}

}  // namespace ipsim::world
