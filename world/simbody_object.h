#pragma once

/// @file
/// Assembly of an ArticulatedObject into a Simbody MultibodySystem. For world-internal use and
/// for modules that add more to the same system (the robot); it exposes Simbody types.

#include <memory>
#include <vector>

#include <Simbody.h>

#include "world/articulated_object.h"
#include "world/joint_friction.h"

namespace ipsim::world {

/// An articulated object's bodies, mobilizers, limit stops, damping and stick-slip friction,
/// added to an existing system (following Simbody's examples: the caller owns the system and its
/// subsystems). Holds the object by value so it may outlive the description it was made from.
class SimbodyObject {
 public:
  /// Adds `object` (which must be valid) to `matter` and `forces`. Transitions of stick-slip
  /// friction go to `friction_log` if it is not null.
  SimbodyObject(SimTK::MultibodySystem& system, SimTK::SimbodyMatterSubsystem& matter,
                SimTK::GeneralForceSubsystem& forces, const ArticulatedObject& object,
                std::vector<FrictionTransition>* friction_log);

  const ArticulatedObject& object() const { return object_; }

  /// The mobilized body of link `link_index`.
  const SimTK::MobilizedBody& LinkBody(int link_index) const;

  /// Configuration q and speed u of joint `joint_index` (movable joints only).
  double JointQ(const SimTK::State& state, int joint_index) const;
  double JointU(const SimTK::State& state, int joint_index) const;

  /// Sets each movable joint to its q0 at rest, sticking unless the forces already in the system
  /// load it beyond its stiction. Call once every force element has been added.
  void SetInitialState(SimTK::State& state) const;

  /// The stick-slip element of joint `joint_index`, or null if the joint has no friction.
  const StickSlipFriction* Friction(int joint_index) const;

 private:
  ArticulatedObject object_;
  std::vector<SimTK::MobilizedBody> link_bodies_;             // Per link.
  std::vector<std::unique_ptr<StickSlipFriction>> friction_;  // Per joint; null if none.
};

}  // namespace ipsim::world
