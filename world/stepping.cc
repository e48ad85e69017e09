#include "world/stepping.h"

#include <cmath>
#include <optional>
#include <stdexcept>

namespace ipsim::world {
namespace {

bool AllFinite(const SimTK::Vector& v) {
  for (int i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

/// Kinetic energy above which a scene of this testbed's scale has certainly blown up.
constexpr double kDivergedKineticEnergy = 1e6;  // J

}  // namespace

std::string ValidateSettings(const SimulationSettings& settings, bool allow_stepper) {
  // Gravity has no bounds in the declaration, but a simulation needs it finite.
  if (!settings.gravity_W.allFinite()) return "gravity: not finite";
  if (!allow_stepper && settings.integrator.type == IntegratorType::kImplicitEuler)
    return "integrator.type: implicit-euler runs only the selector's simulated actions";
  return common::ValidateFields(settings);
}

std::unique_ptr<SimTK::Integrator> MakeIntegrator(const SimTK::MultibodySystem& system,
                                                  const IntegratorSettings& settings) {
  std::unique_ptr<SimTK::Integrator> integrator;
  switch (settings.type) {
    case IntegratorType::kCpodes:
      integrator = std::make_unique<SimTK::CPodesIntegrator>(system, SimTK::CPodes::BDF,
                                                             SimTK::CPodes::Newton);
      break;
    case IntegratorType::kRungeKuttaMerson:
      integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
      break;
    case IntegratorType::kRungeKutta3:
      integrator = std::make_unique<SimTK::RungeKutta3Integrator>(system);
      break;
    case IntegratorType::kRungeKuttaFeldberg:
      integrator = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(system);
      break;
    case IntegratorType::kSemiExplicitEuler2:
      integrator = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
      break;
    case IntegratorType::kVerlet:
      integrator = std::make_unique<SimTK::VerletIntegrator>(system);
      break;
    case IntegratorType::kSundialsCvode:
      throw std::invalid_argument(
          "simulation.integrator.type: cvode runs only the scripted and hand simulations");
    case IntegratorType::kImplicitEuler:
      throw std::invalid_argument(
          "simulation.integrator.type: implicit-euler runs only simulated actions "
          "(world::SimulateAction)");
  }
  integrator->setAccuracy(settings.accuracy);
  integrator->setMaximumStepSize(settings.max_step);
  // CPodes gives up after 500 internal steps between two report times; a stiff contact episode
  // can need more. The run's own step budget (max_steps) is what bounds a runaway simulation.
  integrator->setInternalStepLimit(
      static_cast<int>(std::min<long>(settings.max_steps, 1'000'000'000)));
  // Our events switch constraints on and off; the integrator must re-project afterwards.
  integrator->setProjectEveryStep(false);
  return integrator;
}

CheckedStepper::CheckedStepper(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                               const IntegratorSettings& settings)
    : system_(system), settings_(settings) {
  if (settings.type == IntegratorType::kSundialsCvode) {
    cvode_ = std::make_unique<CvodeIntegrator>(system, initial, settings);
    return;
  }
  integrator_ = MakeIntegrator(system, settings);
  stepper_ = std::make_unique<SimTK::TimeStepper>(system, *integrator_);
  stepper_->initialize(initial);
}

std::optional<CheckedStepper::Divergence> CheckedStepper::StepTo(double time) {
  try {
    if (cvode_)
      cvode_->StepTo(time);
    else
      stepper_->stepTo(time);
  } catch (const std::exception& e) {
    return Divergence{std::string("integrator failure: ") + e.what(), false};
  }
  const SimTK::State& now = state();
  const std::string at = " at t = " + std::to_string(now.getTime()) + " s";
  if (!AllFinite(now.getY())) return Divergence{"non-finite state" + at, false};
  // A stick-slip event at the step's end changes the instance stage: realize again first.
  system_.realize(now, SimTK::Stage::Velocity);
  if (system_.calcKineticEnergy(now) > kDivergedKineticEnergy)
    return Divergence{"kinetic energy blew up" + at, true};
  if (steps() > settings_.max_steps)
    return Divergence{"step budget of " + std::to_string(settings_.max_steps) + " spent" + at,
                      true};
  return std::nullopt;
}

long ReportCount(const SimulationSettings& settings) {
  return std::lround(std::ceil(settings.duration / settings.report_interval - 1e-9));
}

double ReportTime(const SimulationSettings& settings, long r) {
  return std::min(settings.duration, r * settings.report_interval);
}

SteppingOutcome StepAndRecord(const SimTK::MultibodySystem& system, const SimTK::State& initial,
                              const SimulationSettings& settings,
                              const std::function<void(const SimTK::State&)>& record,
                              const ProgressCallback& progress) {
  SteppingOutcome outcome;
  std::optional<CheckedStepper> stepper;
  try {
    stepper.emplace(system, initial, settings.integrator);
  } catch (const std::exception& e) {
    outcome.status = SimulationStatus::kDiverged;
    outcome.message = std::string("integrator failure: ") + e.what();
    outcome.end_time = initial.getTime();
    return outcome;
  }
  record(stepper->state());
  const long reports = ReportCount(settings);
  for (long r = 1; r <= reports; ++r) {
    const double t = ReportTime(settings, r);
    if (const std::optional<CheckedStepper::Divergence> divergence = stepper->StepTo(t)) {
      // A finite state is where the run ended, and is recorded as such.
      if (divergence->state_finite) record(stepper->state());
      outcome.status = SimulationStatus::kDiverged;
      outcome.message = divergence->message;
      break;
    }
    record(stepper->state());
    const double now = stepper->state().getTime();
    if (progress && (std::floor(now) > std::floor(now - settings.report_interval) || r == reports))
      progress(now);
  }
  outcome.end_time = stepper->state().getTime();
  outcome.steps = stepper->steps();
  outcome.realizations = stepper->realizations();
  return outcome;
}

JointRecorder::JointRecorder(const SimbodyObject& object)
    : object_(object), movable_(object.object().MovableJoints()) {
  for (int j : movable_) {
    const Joint& joint = object.object().joints[j];
    JointOutcome outcome;
    outcome.name = joint.name;
    outcome.type = joint.type;
    outcome.min_q = outcome.max_q = joint.q0;
    outcomes_.push_back(outcome);
  }
}

void JointRecorder::AppendColumns(std::vector<std::string>* columns) const {
  for (int j : movable_)
    for (const char* prefix : {"q_", "qdot_", "friction_", "mode_"})
      columns->push_back(prefix + object_.object().joints[j].name);
}

void JointRecorder::Sample(const SimTK::State& state, std::vector<double>* row) {
  for (size_t k = 0; k < movable_.size(); ++k) {
    const int j = movable_[k];
    const double q = object_.JointQ(state, j);
    const double u = object_.JointU(state, j);
    const StickSlipFriction* friction = object_.Friction(j);
    row->push_back(q);
    row->push_back(u);
    row->push_back(friction ? friction->FrictionForce(state) : 0.0);
    row->push_back(friction ? friction->SlidingDirection(state) : (u > 0.0) - (u < 0.0));
    JointOutcome& outcome = outcomes_[k];
    outcome.final_q = q;
    outcome.final_qdot = u;
    outcome.min_q = std::min(outcome.min_q, q);
    outcome.max_q = std::max(outcome.max_q, q);
    outcome.max_abs_qdot = std::max(outcome.max_abs_qdot, std::abs(u));
  }
}

std::vector<JointOutcome> JointRecorder::Finish(
    const std::vector<FrictionTransition>& transitions) const {
  std::vector<JointOutcome> outcomes = outcomes_;
  for (const FrictionTransition& transition : transitions) {
    for (size_t k = 0; k < movable_.size(); ++k) {
      if (movable_[k] != transition.joint) continue;
      JointOutcome& outcome = outcomes[k];
      if (transition.to_sliding) {
        ++outcome.breakaways;
        if (!outcome.breakaway_time) outcome.breakaway_time = transition.time;
      } else {
        ++outcome.rests;
      }
    }
  }
  return outcomes;
}

}  // namespace ipsim::world
