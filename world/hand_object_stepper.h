#pragma once

/// @file
/// The selector's simulator of the hand-object world: the soft hand on its wrist spring and an
/// articulated object, advanced by fixed implicit-Euler steps on the project's own small-tree
/// dynamics (world/rigid_tree.h). The physics is that of the Simbody hand-object world (the same
/// force laws, world/soft_hand_physics.h, and the same exact joint stiction); what differs is the
/// time discretization, which is what makes it fast:
///
/// - one step solves M (v+ - v) = h f(q + h v+, v+) by Newton's method with analytic Jacobians
///   of every force (finger joints, wrist spring, stops and dampers, and each contact's
///   Hertz-Hunt-Crossley normal force and regularized friction), the contact geometry frozen at
///   the step's start and its depth predicted along the normal velocity;
/// - a sticking object joint is held at v = 0 exactly and its holding force compared with the
///   stiction after each solve; a sliding one feels its kinetic friction and sticks in the step
///   where its velocity would change sign (discrete Coulomb friction, no creep);
/// - the contact candidates are the hand-object primitive pairs whose bounding spheres can meet.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/pose.h"
#include "world/articulated_object.h"
#include "world/contact_geometry.h"
#include "world/soft_hand.h"

namespace ipsim::world {

/// What a HandObjectStepper spent.
struct StepperStatistics {
  long steps = 0;                 ///< Time steps taken.
  long force_evaluations = 0;     ///< Newton residuals (with their Jacobians) evaluated.
  long solves = 0;                ///< Newton solves: more than steps where stiction switched.
  long factorizations = 0;        ///< LU factorizations of the Newton matrix.
  long contact_queries = 0;       ///< Narrow-phase primitive pair tests.
  long friction_transitions = 0;  ///< Stick-to-slide and slide-to-stick switches of the object.
};

/// A hand primitive touching an object primitive.
struct HandObjectContact {
  int hand_body = 0;     ///< 0 for the palm, 1 + i for finger segment i (HandContactShape::body).
  int object_link = 0;   ///< Index into the object's links.
  int object_shape = 0;  ///< Index into that link's shapes, as ContactShapesOf() lists them.
  ContactPoint contact;  ///< In the world frame, the normal from the object to the hand.
};

/// The hand-object world on fixed implicit-Euler steps.
class HandObjectStepper {
 public:
  /// Assembles the world at rest: each object joint at q0 and sticking where it has stiction,
  /// the fingers straight, the palm at the command's first pose. Throws std::invalid_argument
  /// for an invalid object, hand or command, or a non-positive `time_step` (seconds).
  HandObjectStepper(const ArticulatedObject& object, const SoftHandDescription& hand,
                    const HandCommand& command, const Eigen::Vector3d& gravity_W, double time_step);
  ~HandObjectStepper();
  HandObjectStepper(const HandObjectStepper&) = delete;
  HandObjectStepper& operator=(const HandObjectStepper&) = delete;

  /// The simulated time, seconds.
  double time() const;

  /// Steps to `time` (>= time()) with equal steps of at most the time step. Returns "" or, once
  /// the state is no longer finite or a speed exceeds any physical one, why (it then stays at the
  /// last good state and every later call returns the same message).
  std::string AdvanceTo(double time);

  /// Object joint `joint`'s configuration and rate now (0 for a rigid joint).
  double JointQ(int joint) const;
  double JointU(int joint) const;
  /// Whether joint `joint` is held by its stiction now (false without stiction).
  bool IsSticking(int joint) const;

  /// The number of touching hand-object primitive pairs now.
  int CountContacts() const;
  /// The deepest penetration of a hand primitive into an object primitive now, metres.
  double DeepestPenetration() const;
  /// Every touching hand-object primitive pair now.
  std::vector<HandObjectContact> Contacts() const;
  /// The palm's pose X_WH now.
  common::Pose PalmPose() const;
  /// The palm's pose now, then every finger segment's (fingers first, root to tip).
  std::vector<common::Pose> HandBodyPoses() const;
  /// Every pseudo-joint's angle now, fingers first then the thumb, root to tip.
  Eigen::VectorXd FingerAngles() const;

  StepperStatistics statistics() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::world
