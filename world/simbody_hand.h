#pragma once

/// @file
/// The soft hand's bodies and force elements in a Simbody system: the pseudo-rigid fingers, their
/// actuation, and the compliant contact with an articulated object. World-internal; exposes
/// Simbody. Used by the hand-object world (palm free, driven at the wrist) and by the robot
/// (palm welded to the arm's flange through the F/T sensor).

#include <functional>
#include <vector>

#include <Simbody.h>

#include "world/simbody_object.h"
#include "world/soft_hand.h"

namespace ipsim::world {

/// A soft hand added to a Simbody system.
class SimbodyHand {
 public:
  /// The actuation pressure in [0, 1] at a state (a time profile, or a commanded value).
  using PressureSource = std::function<double(const SimTK::State&)>;

  /// Adds the palm and fingers of `hand` to the matter subsystem of `parent` and their joint
  /// forces to `forces`. Throws std::invalid_argument for an invalid hand.
  /// The palm frame (the hand frame H) hangs from `parent` at X_PF: on a Free mobilizer if
  /// `free_palm`, else welded.
  SimbodyHand(SimTK::GeneralForceSubsystem& forces, const SoftHandDescription& hand,
              SimTK::MobilizedBody& parent, const common::Pose& X_PF, bool free_palm,
              PressureSource pressure);

  /// Adds compliant contact between the hand and every link shape of `object`.
  void AddContactWith(SimTK::GeneralForceSubsystem& forces, const SimbodyObject& object);

  const SimTK::MobilizedBody& palm() const { return palm_; }
  const std::vector<SimTK::MobilizedBody>& segments() const { return segments_; }

  /// The number of touching hand-object primitive pairs (0 before AddContactWith).
  int CountContacts(const SimTK::State& state) const;

  /// The deepest penetration of a hand primitive into an object primitive, metres (0 without
  /// contact). Requires Stage::Position.
  double DeepestPenetration(const SimTK::State& state) const;

  /// Every pseudo-joint's angle, fingers first then the thumb, root to tip.
  std::vector<double> FingerAngles(const SimTK::State& state) const;

  struct BodyShape;
  class Contact;

 private:
  SoftHandDescription hand_;
  SimTK::MobilizedBody palm_;
  std::vector<SimTK::MobilizedBody> segments_;
  const Contact* contact_ = nullptr;  // Owned by the force subsystem.
};

}  // namespace ipsim::world
