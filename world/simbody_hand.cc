#include "world/simbody_hand.h"

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "world/contact_geometry.h"
#include "world/simbody_conversions.h"
#include "world/soft_hand_physics.h"

namespace ipsim::world {
namespace {

/// The hand's bodies in a Simbody system.
struct HandBodies {
  SimTK::MobilizedBody palm;
  std::vector<SimTK::MobilizedBody> segments;  ///< Every finger and thumb segment.
};

/// Adds the palm (free or welded to `parent`) and the finger chains.
HandBodies AddHand(const SoftHandDescription& hand, SimTK::MobilizedBody& parent,
                   const common::Pose& X_PF, bool free_palm) {
  HandBodies bodies;
  const Inertial palm = PalmInertial(hand);
  if (free_palm)
    bodies.palm =
        SimTK::MobilizedBody::Free(parent, ToTransform(X_PF), ToBody(palm), SimTK::Transform());
  else
    bodies.palm =
        SimTK::MobilizedBody::Weld(parent, ToTransform(X_PF), ToBody(palm), SimTK::Transform());

  // Simbody's pin turns about its frames' z: R_HF takes z to sign * x (the chain's bending
  // axis), and the segment's body frame keeps the parent's orientation at angle 0.
  for (const FingerChain& chain : FingerChains(hand)) {
    const Eigen::Matrix3d R_HF =
        Eigen::AngleAxisd(chain.sign * M_PI / 2.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const SimTK::Body::Rigid body = ToBody(SegmentInertial(hand, chain));
    SimTK::MobilizedBody parent = bodies.palm;
    for (int s = 0; s < hand.segments; ++s) {
      const common::Pose X_PF{R_HF, SegmentJointLocation(hand, chain, s)};
      SimTK::MobilizedBody::Pin segment(parent, ToTransform(X_PF), body,
                                        ToTransform(common::Pose{R_HF, Eigen::Vector3d::Zero()}));
      bodies.segments.push_back(segment);
      parent = segment;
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
    const double pressure = pressure_(state);
    for (const SimTK::MobilizedBody& segment : segments_) {
      const double q = segment.getOneQ(state, SimTK::MobilizerQIndex(0));
      const double u = segment.getOneU(state, SimTK::MobilizerUIndex(0));
      const double tau = FingerJointTorque(hand_, pressure, q, u);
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
  bool only_boxes_and_meshes = false;  // See HandContactShape.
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
        if (HandContactShape{0, hand_[a].shape, hand_[a].only_boxes_and_meshes}.Meets(
                object_[b].shape))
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
      const Eigen::Vector3d f_A = ContactForceOnHand(params_, contact.depth, contact.n_W, v_rel);
      if (f_A.isZero(0.0)) return;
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

/// The hand's contact primitives on its Simbody bodies.
std::vector<SimbodyHand::BodyShape> HandShapes(const HandBodies& bodies,
                                               const SoftHandDescription& hand) {
  std::vector<SimbodyHand::BodyShape> shapes;
  for (const HandContactShape& shape : HandContactShapes(hand))
    shapes.push_back({shape.body == 0 ? bodies.palm : bodies.segments[shape.body - 1], shape.shape,
                      shape.only_boxes_and_meshes});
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
