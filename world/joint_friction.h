#pragma once

/// @file
/// Coulomb friction with true stiction for a one-DoF Simbody mobilizer. Simbody's own friction
/// elements are regularized (a joint at rest creeps under any load), so this one switches between
/// an exact stick phase and a kinetic slip phase with events. World-internal; exposes Simbody.

#include <memory>
#include <vector>

#include <Simbody.h>

#include "world/articulated_object.h"

namespace ipsim::world {

/// A switch between sticking and sliding, as recorded during a simulation.
struct FrictionTransition {
  double time = 0.0;       ///< Seconds.
  int joint = -1;          ///< Index into ArticulatedObject::joints.
  bool to_sliding = true;  ///< Breakaway (true) or coming to rest (false).
  int direction = 0;       ///< Direction of sliding (+1/-1) after a breakaway, 0 otherwise.
};

/// Stick-slip friction on the single mobility of a mobilizer.
///
/// Sticking: a Constraint::ConstantSpeed holds u = 0 exactly, so a joint at rest does not drift;
/// its multiplier is the friction force needed to hold the joint. When that force would exceed
/// the stiction (an event on stiction - |reaction|), the constraint is released and a kinetic
/// friction force of constant magnitude opposes the sliding direction. When the velocity returns
/// to zero (an event on direction * u), the joint sticks again unless the stiction cannot hold
/// it, in which case it slides off in the direction of the load. Events are localized by the
/// integrator to its accuracy, so breakaway happens within that accuracy of the stiction.
class StickSlipFriction {
 public:
  /// Adds the constraint, the kinetic force and the two events to `system`. The joint starts
  /// sticking. `log`, if not null, receives every transition and must outlive the system.
  StickSlipFriction(SimTK::MultibodySystem& system, SimTK::GeneralForceSubsystem& forces,
                    SimTK::MobilizedBody& mobod, int joint_index, const JointFriction& friction,
                    std::vector<FrictionTransition>* log);

  /// True while the joint is held by stiction.
  bool IsSticking(const SimTK::State& state) const;

  /// +1 or -1 while sliding, 0 while sticking.
  int SlidingDirection(const SimTK::State& state) const;

  /// The generalized friction force acting on the joint now: the constraint's reaction while
  /// sticking, -direction * kinetic while sliding. Requires Stage::Acceleration.
  double FrictionForce(const SimTK::State& state) const;

  /// Forces `state` into sticking (u = 0), as at the start of a simulation.
  void Stick(SimTK::State& state) const;

  /// Releases the joint if it is sticking under a load above the stiction. Events only see the
  /// load cross the stiction; a simulation calls this once its initial state is set, where the
  /// load may already be above it.
  void BreakAwayIfOverloaded(SimTK::State& state) const;

  /// Shared between the constraint, the force element and the event handler.
  struct Shared;

 private:
  std::shared_ptr<Shared> shared_;
};

}  // namespace ipsim::world
