#include "world/simbody_object.h"

#include "world/simbody_conversions.h"

#include <queue>
#include <stdexcept>

namespace ipsim::world {
namespace {

/// R_JF: a rotation of the joint frame whose `mobilizer_axis` (x for Simbody's Slider, z for its
/// Pin) lies along the joint axis.
common::Pose AlignAxis(const Eigen::Vector3d& mobilizer_axis, const Eigen::Vector3d& axis_J) {
  common::Pose X_JF;
  X_JF.R = Eigen::Quaterniond::FromTwoVectors(mobilizer_axis, axis_J).toRotationMatrix();
  return X_JF;
}

}  // namespace

SimbodyObject::SimbodyObject(SimTK::MultibodySystem& system, SimTK::SimbodyMatterSubsystem& matter,
                             SimTK::GeneralForceSubsystem& forces, const ArticulatedObject& object,
                             std::vector<FrictionTransition>* friction_log)
    : object_(object), link_bodies_(object.links.size()), friction_(object.joints.size()) {
  if (std::string error = Validate(object_); !error.empty())
    throw std::invalid_argument("object '" + object_.name + "': " + error);
  const int root = object_.RootLink();
  link_bodies_[root] =
      SimTK::MobilizedBody::Weld(matter.updGround(), ToTransform(object_.X_WR),
                                 ToBody(object_.links[root].inertial), SimTK::Transform());
  // Simbody needs every parent before its children: add joints breadth-first from the root.
  std::queue<int> ready;
  ready.push(root);
  while (!ready.empty()) {
    const std::string& parent_name = object_.links[ready.front()].name;
    ready.pop();
    for (size_t j = 0; j < object_.joints.size(); ++j) {
      const Joint& joint = object_.joints[j];
      if (joint.parent != parent_name) continue;
      const int parent = object_.FindLink(joint.parent);
      const int child = object_.FindLink(joint.child);
      const SimTK::Body::Rigid body = ToBody(object_.links[child].inertial);
      SimTK::MobilizedBody& parent_body = link_bodies_[parent];
      switch (joint.type) {
        case common::JointType::kDisconnected:
          throw std::invalid_argument("joint '" + joint.name +
                                      "': an object's joint cannot be disconnected");
        case common::JointType::kRigid:
          link_bodies_[child] = SimTK::MobilizedBody::Weld(parent_body, ToTransform(joint.X_PJ),
                                                           body, SimTK::Transform());
          break;
        case common::JointType::kPrismatic:
        case common::JointType::kRevolute: {
          const bool prismatic = joint.type == common::JointType::kPrismatic;
          const common::Pose X_JF = AlignAxis(
              prismatic ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ(), joint.axis_J);
          const SimTK::Transform X_PF = ToTransform(joint.X_PJ * X_JF);
          const SimTK::Transform X_CM = ToTransform(X_JF);
          if (prismatic)
            link_bodies_[child] = SimTK::MobilizedBody::Slider(parent_body, X_PF, body, X_CM);
          else
            link_bodies_[child] = SimTK::MobilizedBody::Pin(parent_body, X_PF, body, X_CM);
          SimTK::MobilizedBody& mobod = link_bodies_[child];
          if (joint.limits) {
            SimTK::Force::MobilityLinearStop(
                forces, mobod, SimTK::MobilizerQIndex(0), joint.limits->stop_stiffness,
                joint.limits->stop_dissipation, joint.limits->lower, joint.limits->upper);
          }
          if (joint.friction.damping > 0.0)
            SimTK::Force::MobilityLinearDamper(forces, mobod, SimTK::MobilizerUIndex(0),
                                               joint.friction.damping);
          if (joint.friction.stiction > 0.0)
            friction_[j] = std::make_unique<StickSlipFriction>(
                system, forces, mobod, static_cast<int>(j), joint.friction, friction_log);
          break;
        }
      }
      ready.push(child);
    }
  }
}

const SimTK::MobilizedBody& SimbodyObject::LinkBody(int link_index) const {
  return link_bodies_.at(link_index);
}

namespace {
const SimTK::MobilizedBody& JointBody(const ArticulatedObject& object,
                                      const std::vector<SimTK::MobilizedBody>& bodies,
                                      int joint_index) {
  return bodies.at(object.FindLink(object.joints.at(joint_index).child));
}
}  // namespace

double SimbodyObject::JointQ(const SimTK::State& state, int joint_index) const {
  return JointBody(object_, link_bodies_, joint_index).getOneQ(state, SimTK::MobilizerQIndex(0));
}

double SimbodyObject::JointU(const SimTK::State& state, int joint_index) const {
  return JointBody(object_, link_bodies_, joint_index).getOneU(state, SimTK::MobilizerUIndex(0));
}

void SimbodyObject::SetInitialState(SimTK::State& state) const {
  for (int j : object_.MovableJoints()) {
    const SimTK::MobilizedBody& mobod = JointBody(object_, link_bodies_, j);
    mobod.setOneQ(state, SimTK::MobilizerQIndex(0), object_.joints[j].q0);
    mobod.setOneU(state, SimTK::MobilizerUIndex(0), 0.0);
    if (friction_[j]) friction_[j]->Stick(state);
  }
  for (int j : object_.MovableJoints())
    if (friction_[j]) friction_[j]->BreakAwayIfOverloaded(state);
}

const StickSlipFriction* SimbodyObject::Friction(int joint_index) const {
  return friction_.at(joint_index).get();
}

}  // namespace ipsim::world
