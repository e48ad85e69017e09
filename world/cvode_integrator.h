#pragma once

/// @file
/// An integrator driver of our own on SUNDIALS CVODE (BDF, Newton) for Simbody systems: Simbody
/// computes the dynamics and handles the events, CVODE integrates, localizes the event witnesses'
/// roots and restarts only where a handler changed the dynamics. World-internal; exposes Simbody.

#include <memory>
#include <string>

#include <Simbody.h>

#include "world/simulation.h"

namespace ipsim::world {

/// What a CvodeIntegrator spent, summed over every restart of CVODE.
struct CvodeStatistics {
  long steps = 0;               ///< Successful steps.
  long rhs_evals = 0;           ///< Right-hand sides asked by CVODE (predictor, Newton, restarts).
  long jacobian_rhs_evals = 0;  ///< Right-hand sides spent on finite-difference Jacobians.
  long jacobian_evals = 0;      ///< Jacobians formed.
  long root_evals = 0;          ///< Evaluations of the event witnesses.
  long newton_iterations = 0;   ///< Nonlinear (Newton) iterations.
  long convergence_failures = 0;  ///< Newton convergence failures.
  long error_test_failures = 0;   ///< Local error test failures.
  long linear_setups = 0;         ///< Iteration matrix factorizations.
  long events = 0;                ///< Triggered event occurrences handled.
  long restarts = 0;              ///< CVodeReInit calls after events that changed the dynamics.
  long realizations = 0;  ///< Realizations of the system (the cost driver), all causes together.
};

/// Integrates a Simbody system's continuous state y = (q, u, z) with CVODE's variable-order BDF
/// method and Newton iteration on a dense linear system.
///
/// Why not Simbody's CPodesIntegrator: it cannot be given a Jacobian (its Newton matrix is a
/// difference quotient over every state), it fixes Newton's convergence coefficient at 0.01 and
/// it restarts at every event. This driver asks CVODE for CVODE's defaults where Simbody does not
/// need to differ, restarts only after an event handler changed the dynamics, and forms the
/// Newton Jacobian itself by finite differences (see the .cc for how it saves evaluations).
///
/// Events: every event trigger (witness) of the system is a CVODE root function with the
/// trigger's transition direction; a root found is handed to System::handleEvents() at the time
/// CVODE localized it to (the witness has just crossed), as Simbody's TimeStepper does. Scheduled
/// events (System::calcTimeOfNextScheduledEvent) are stepped to exactly and handled likewise.
/// Scheduled reports and every-step events are not supported (this project uses neither).
///
/// Deterministic: the same system, state and settings give the same bits.
class CvodeIntegrator {
 public:
  /// Starts at `initial` (realized and projected onto the constraints first, as Simbody's
  /// integrators do). Throws std::runtime_error if CVODE cannot be set up.
  CvodeIntegrator(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                  const IntegratorSettings& settings);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Integrates to `time` (>= the current time), handling the events on the way. Stops early,
  /// without throwing, once `max_steps` steps are spent. Throws std::runtime_error when CVODE
  /// fails (the state then stays at the last good time).
  void StepTo(double time);

  /// The state reached, realized to Stage::Velocity.
  const SimTK::State& state() const;

  /// What was spent so far.
  CvodeStatistics statistics() const;

  /// Implementation, shared with CVODE's callbacks.
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::world
