#pragma once

/// @file
/// Whether the open soft hand fits where an action puts it, without building a simulation: the
/// same contact primitives and pairs as the hand-object stepper, at the hand's starting pose.

#include <utility>
#include <vector>

#include "common/pose.h"
#include "world/articulated_object.h"
#include "world/contact_geometry.h"
#include "world/soft_hand.h"
#include "world/soft_hand_physics.h"

namespace ipsim::world {

/// The open hand (every finger straight, as a simulation of an action starts it) against one
/// object at its joints' initial configurations. Cheap to query many times: the object's contact
/// primitives are placed in the world once, at construction.
class HandClearance {
 public:
  /// Keeps the primitives of `object` at q0 and of `hand`; refers to neither afterwards.
  HandClearance(const ArticulatedObject& object, const SoftHandDescription& hand);

  /// How deep the open hand with its frame at X_WH reaches into the object: the deepest
  /// penetration over the hand-object primitive pairs that make contact (those
  /// HandContactShape::Meets() admits), metres; 0 where the hand is clear. The reduced world
  /// refuses to start an action whose hand is deeper than
  /// ActionDecisionOptions::max_initial_penetration.
  double Penetration(const common::Pose& X_WH) const;

  /// Whether Penetration(X_WH) is at most `tolerance`; stops at the first pair deeper.
  bool Fits(const common::Pose& X_WH, double tolerance) const;

 private:
  /// Calls visit(depth) for every pair in contact until it returns false.
  template <typename Visit>
  void ForEachContact(const common::Pose& X_WH, Visit visit) const;

  std::vector<std::pair<HandContactShape, common::Pose>> hand_H_;  // Primitive, X_HS.
  std::vector<std::pair<ContactShape, common::Pose>> object_W_;    // Primitive, X_WS.
};

}  // namespace ipsim::world
