#pragma once

/// @file
/// Joint-space impedance control with gravity compensation for a simulated arm, sampled and held
/// at a fixed control period as the real WAM's 500 Hz controller is.
///
/// World-internal: its interface takes Simbody's State and subsystems. The gains are in
/// world/joint_impedance_gains.h; code outside world/ drives the controller through
/// world::RobotSimulation.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "world/joint_impedance_gains.h"

namespace SimTK {
class State;
class MultibodySystem;
class SimbodyMatterSubsystem;
class GeneralForceSubsystem;
}  // namespace SimTK

namespace ipsim::world {

class SimbodyObject;

/// A joint-space impedance controller with gravity compensation acting on some movable joints of
/// an arm that world::SimbodyObject added to a Simbody system. At every control tick (t = k *
/// period, k integer) it samples the state and computes per joint
///
///     tau = clamp(K (q_d - q) + D (qdot_d - qdot) + g(q), -limit, limit),
///
/// which it then holds until the next tick (zero-order hold), as the real robot's controller does.
/// g(q) are the generalized forces that cancel gravity at the sampled configuration: those of
/// every body the joint carries, payloads mobilized on the arm included.
///
/// In Simbody terms: a PeriodicEventHandler samples and writes the torques to a discrete state
/// variable, and a Force::Custom applies that variable. The torques therefore change only in event
/// handlers, which every Simbody integrator (CPodes, the Runge-Kutta family, ...) is reinitialized
/// after by the TimeStepper; between ticks the applied force is smooth (constant), so error control
/// never has to resolve the discontinuity.
///
/// The targets (q_d, qdot_d) are discrete state variables too, but only the ticks read them: a new
/// target takes effect at the first tick that has not yet been executed, as a set point sent to the
/// real robot takes effect at its next control cycle. Changing it never changes the continuous
/// dynamics, so it is safe between TimeStepper::stepTo() calls without reinitializing anything:
///
///     stepper.stepTo(t);
///     controller.SetTarget(stepper.updIntegrator().updAdvancedState(), q_d, qdot_d);
///     stepper.stepTo(t + dt);  // The tick at or after t uses the new target.
///
/// (The advanced state, not a copy of getState(): getState() may be interpolated back to the report
/// time, while the integrator continues from the advanced one, whose discrete variables it carries
/// to the next tick even where, as CPodes does, it stepped past that tick and backs up to it.)
/// Restarting instead with TimeStepper::initialize() on a changed copy also works, but makes the
/// tick at the current time, if any, run again.
///
/// With CPodes, a report time a rounding error past a tick (0.1 + 0.001 r against k * 0.002) makes
/// CPODES print "tout too close to t0" to stderr; Simbody recovers (it just sets the time), so the
/// message is harmless, and report times that are multiples of the period avoid it.
///
/// The handle shares its data with the elements it added; the system must outlive every call that
/// takes a State.
class JointImpedanceController {
 public:
  using Gains = JointImpedanceGains;

  /// Adds the controller of the movable joints `joint_indices` (indices into
  /// arm.object().joints, distinct) to `system`: a force element to `forces` and an event handler
  /// to `system`. `gravity_W` (m/s^2) must equal the gravity that acts in the system. Call before
  /// the system's topology is realized. The initial target is each joint's q0 at rest; the held
  /// torque is zero until the first tick (which, for a simulation that starts at a multiple of the
  /// period, is at the start). Throws std::invalid_argument for a joint that does not move, a
  /// repeated joint or unusable gains (see Validate()).
  JointImpedanceController(SimTK::MultibodySystem& system, SimTK::SimbodyMatterSubsystem& matter,
                           SimTK::GeneralForceSubsystem& forces, const SimbodyObject& arm,
                           std::vector<int> joint_indices, Gains gains,
                           const Eigen::Vector3d& gravity_W);

  /// The controlled joints, indices into the arm's ArticulatedObject::joints.
  const std::vector<int>& joint_indices() const;
  int num_joints() const { return static_cast<int>(joint_indices().size()); }
  const Gains& gains() const;

  /// Sets the target configuration and speed; takes effect at the next tick (see the class
  /// comment). Throws std::invalid_argument for a wrong size or a non-finite entry.
  void SetTarget(SimTK::State& state, const Eigen::VectorXd& q_desired,
                 const Eigen::VectorXd& qdot_desired) const;

  /// Sets the target to the current configuration at zero speed (the arm holds where it is).
  void InitializeTargetsToCurrent(SimTK::State& state) const;

  /// Performs a control tick now: samples `state` and holds the resulting torques. Ticks happen on
  /// their own during a simulation; this is for a state that starts between ticks (whose torques
  /// would otherwise be zero until the first one). It changes the dynamics, so call it before
  /// TimeStepper::initialize(), not between stepTo() calls.
  void Sample(SimTK::State& state) const;

  /// The target configuration and speed held in `state`.
  Eigen::VectorXd TargetPosition(const SimTK::State& state) const;
  Eigen::VectorXd TargetVelocity(const SimTK::State& state) const;

  /// The torques being applied (held since the last tick), N m.
  Eigen::VectorXd CommandedTorque(const SimTK::State& state) const;

  /// The time of the tick that computed CommandedTorque(), seconds; -infinity before the first.
  double SampleTime(const SimTK::State& state) const;

  /// Configuration and speed of the controlled joints in `state`.
  Eigen::VectorXd JointPositions(const SimTK::State& state) const;
  Eigen::VectorXd JointVelocities(const SimTK::State& state) const;

  /// g(q): the generalized forces that cancel gravity on the controlled joints at the
  /// configuration of `state`, N m (whether or not the gains compensate it).
  Eigen::VectorXd GravityTorque(const SimTK::State& state) const;

  /// The block of the mass matrix M(q) at `state` that couples the controlled joints (rows and
  /// columns in their order), kg m^2. For choosing gains: M_ii is the inertia a joint moves while
  /// the others are held, 1 / (M^-1)_ii the one while they are free. Under the zero-order hold the
  /// damping alone is stable only while every eigenvalue of M^-1 diag(D) times the period is below
  /// 2 (well below 1 to be safe). D_i = 2 sqrt(K_i M_ii), critical for a joint on its own, can
  /// break that at the shoulder of a coupled arm (it does at 40 rad/s on the arms of the tests);
  /// 1 / (M^-1)_ii in place of M_ii keeps it.
  Eigen::MatrixXd MassMatrix(const SimTK::State& state) const;

  /// Shared between the handle, the force element and the event handler.
  struct Shared;

 private:
  std::shared_ptr<Shared> shared_;
};

}  // namespace ipsim::world
