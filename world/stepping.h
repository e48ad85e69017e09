#pragma once

/// @file
/// What every simulation of the world shares: integrator construction, stepping to report times
/// with divergence checks, and recording the object's joints. World-internal; exposes Simbody.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Simbody.h>

#include "world/cvode_integrator.h"
#include "world/joint_friction.h"
#include "world/simbody_object.h"
#include "world/simulation.h"

namespace ipsim::world {

/// Checks simulation settings; returns "" or a message with the key relative to "simulation.".
/// Only SimulateAction() passes `allow_stepper`: the other simulations refuse implicit-euler.
std::string ValidateSettings(const SimulationSettings& settings, bool allow_stepper = false);

/// The Simbody integrator `settings` ask for, on `system`. Throws std::invalid_argument for
/// IntegratorType::kSundialsCvode, which is no SimTK::Integrator (CheckedStepper runs it).
std::unique_ptr<SimTK::Integrator> MakeIntegrator(const SimTK::MultibodySystem& system,
                                                  const IntegratorSettings& settings);

/// The number of report times after t = 0 in a run of `settings`: the last is its duration.
long ReportCount(const SimulationSettings& settings);

/// Report time r (1 to ReportCount()): r report intervals, never past the duration.
double ReportTime(const SimulationSettings& settings, long r);

/// How a stepped simulation ended.
struct SteppingOutcome {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;
  double end_time = 0.0;
  long steps = 0;
  long realizations = 0;
};

/// Integrates `system` step by step with the settings' integrator, watching for divergence: a
/// non-finite state, a kinetic-energy blow-up, an integrator failure or a spent step budget.
/// Simbody's integrators run under a SimTK::TimeStepper; kSundialsCvode under a CvodeIntegrator.
class CheckedStepper {
 public:
  /// Starts at `initial`.
  CheckedStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                 const IntegratorSettings& settings);

  /// Why a simulation stopped being trustworthy.
  struct Divergence {
    std::string message;        ///< E.g. "kinetic energy blew up at t = 0.31 s".
    bool state_finite = false;  ///< Whether the state reached may still be recorded.
  };

  /// Integrates to `time` (>= the current time). Returns the divergence met on the way, if any
  /// (the stepper then stays where it stopped).
  std::optional<Divergence> StepTo(double time);

  /// The state reached.
  const SimTK::State& state() const { return cvode_ ? cvode_->state() : integrator_->getState(); }
  /// Integrator steps and realizations so far.
  long steps() const {
    return cvode_ ? cvode_->statistics().steps : integrator_->getNumStepsTaken();
  }
  long realizations() const {
    return cvode_ ? cvode_->statistics().realizations : integrator_->getNumRealizations();
  }
  /// The CVODE driver's statistics; null unless it is the integrator in use.
  const CvodeIntegrator* cvode() const { return cvode_.get(); }

 private:
  const SimTK::MultibodySystem& system_;
  IntegratorSettings settings_;
  // Either a Simbody integrator under a time stepper, or the CVODE driver.
  std::unique_ptr<SimTK::Integrator> integrator_;
  std::unique_ptr<SimTK::TimeStepper> stepper_;
  std::unique_ptr<CvodeIntegrator> cvode_;
};

/// Integrates `system` from `initial` to settings.duration, calling `record` at t = 0 and at every
/// report time, and `progress` about once per simulated second. Stops early, recording why, on a
/// non-finite state, a kinetic-energy blow-up, an integrator failure or a spent step budget.
SteppingOutcome StepAndRecord(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                              const SimulationSettings& settings,
                              const std::function<void(const SimTK::State&)>& record,
                              const ProgressCallback& progress);

/// Copies how stepping ended into a simulation result (SimulationResult, HandSimulationResult).
template <typename Result>
void CopyOutcome(const SteppingOutcome& outcome, Result* result) {
  result->status = outcome.status;
  result->message = outcome.message;
  result->end_time = outcome.end_time;
  result->steps = outcome.steps;
  result->realizations = outcome.realizations;
}

/// Records the object's movable joints: the columns q_, qdot_, friction_ and mode_ per joint, and
/// their JointOutcome.
class JointRecorder {
 public:
  explicit JointRecorder(const SimbodyObject& object);

  /// Appends the column names for every movable joint.
  void AppendColumns(std::vector<std::string>* columns) const;

  /// Appends the values at `state` (realized to Acceleration) and updates the outcomes.
  void Sample(const SimTK::State& state, std::vector<double>* row);

  /// The outcomes, with breakaway times and counts taken from `transitions`.
  std::vector<JointOutcome> Finish(const std::vector<FrictionTransition>& transitions) const;

 private:
  const SimbodyObject& object_;
  std::vector<int> movable_;
  std::vector<JointOutcome> outcomes_;
};

}  // namespace ipsim::world
