#include "world/simulation.h"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <Simbody.h>

#include "world/simbody_object.h"

namespace ipsim::world {

const char* ToString(IntegratorType type) {
  switch (type) {
    case IntegratorType::kCpodes:
      return "cpodes";
    case IntegratorType::kRungeKuttaMerson:
      return "rk-merson";
    case IntegratorType::kRungeKutta3:
      return "rk3";
    case IntegratorType::kRungeKuttaFeldberg:
      return "rk-feldberg";
    case IntegratorType::kSemiExplicitEuler2:
      return "semi-explicit-euler2";
    case IntegratorType::kVerlet:
      return "verlet";
  }
  return "unknown";
}

bool ParseIntegratorType(const std::string& name, IntegratorType* type) {
  for (IntegratorType candidate :
       {IntegratorType::kCpodes, IntegratorType::kRungeKuttaMerson, IntegratorType::kRungeKutta3,
        IntegratorType::kRungeKuttaFeldberg, IntegratorType::kSemiExplicitEuler2,
        IntegratorType::kVerlet}) {
    if (name == ToString(candidate)) {
      *type = candidate;
      return true;
    }
  }
  return false;
}

namespace {

Eigen::Vector3d ToEigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
SimTK::Vec3 ToVec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// Applies one scripted interaction to its link point.
class ScriptedInteractionForce : public SimTK::Force::Custom::Implementation {
 public:
  ScriptedInteractionForce(Interaction interaction, SimTK::MobilizedBody body)
      : interaction_(std::move(interaction)),
        body_(std::move(body)),
        p_BP_(ToVec3(InteractionPoint(interaction_))) {}

  /// The force on the point in the world frame. Requires Stage::Velocity.
  Eigen::Vector3d Force(const SimTK::State& state) const {
    const Eigen::Vector3d p_WP = ToEigen(body_.findStationLocationInGround(state, p_BP_));
    const Eigen::Vector3d v_WP = ToEigen(body_.findStationVelocityInGround(state, p_BP_));
    return InteractionForce(interaction_, state.getTime(), p_WP, v_WP);
  }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    body_.applyForceToBodyPoint(state, p_BP_, ToVec3(Force(state)), body_forces);
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

 private:
  Interaction interaction_;
  SimTK::MobilizedBody body_;
  SimTK::Vec3 p_BP_;
};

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
  }
  integrator->setAccuracy(settings.accuracy);
  integrator->setMaximumStepSize(settings.max_step);
  // Our events switch constraints on and off; the integrator must re-project afterwards.
  integrator->setProjectEveryStep(false);
  return integrator;
}

std::string ValidateSettings(const SimulationSettings& settings) {
  if (!(settings.duration > 0.0) || !std::isfinite(settings.duration))
    return "duration: must be positive";
  if (!(settings.report_interval > 0.0) || !std::isfinite(settings.report_interval))
    return "report_interval: must be positive";
  if (!settings.gravity_W.allFinite()) return "gravity: not finite";
  const IntegratorSettings& integrator = settings.integrator;
  if (!(integrator.accuracy > 0.0 && integrator.accuracy < 1.0))
    return "integrator.accuracy: must lie in (0, 1)";
  if (!(integrator.max_step > 0.0)) return "integrator.max_step: must be positive";
  if (integrator.max_steps <= 0) return "integrator.max_steps: must be positive";
  return "";
}

bool AllFinite(const SimTK::Vector& v) {
  for (int i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

/// Kinetic energy above which a mechanism of this testbed's scale has certainly blown up.
constexpr double kDivergedKineticEnergy = 1e6;  // J

}  // namespace

SimulationResult Simulate(const ArticulatedObject& object,
                          const std::vector<Interaction>& interactions,
                          const SimulationSettings& settings, const ProgressCallback& progress) {
  if (std::string error = ValidateSettings(settings); !error.empty())
    throw std::invalid_argument("simulation." + error);
  for (size_t i = 0; i < interactions.size(); ++i) {
    const std::string where = "interactions[" + std::to_string(i) + "].";
    if (std::string error = Validate(interactions[i]); !error.empty())
      throw std::invalid_argument(where + error);
    if (object.FindLink(InteractionLink(interactions[i])) < 0)
      throw std::invalid_argument(where + "link: unknown link '" +
                                  InteractionLink(interactions[i]) + "'");
  }

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  std::vector<FrictionTransition> transitions;
  const SimbodyObject simbody_object(system, matter, forces, object, &transitions);
  SimTK::Force::Gravity(forces, matter, ToVec3(settings.gravity_W));
  std::vector<const ScriptedInteractionForce*> scripted;
  for (const Interaction& interaction : interactions) {
    auto* force = new ScriptedInteractionForce(
        interaction, simbody_object.LinkBody(object.FindLink(InteractionLink(interaction))));
    SimTK::Force::Custom(forces, force);  // The force subsystem owns `force`.
    scripted.push_back(force);
  }
  system.setUseUniformBackground(true);

  SimTK::State state = system.realizeTopology();
  simbody_object.SetInitialState(state);

  const std::vector<int> movable = object.MovableJoints();
  SimulationResult result;
  result.series.columns.push_back("t");
  for (int j : movable) {
    const std::string& name = object.joints[j].name;
    for (const char* prefix : {"q_", "qdot_", "friction_", "mode_"})
      result.series.columns.push_back(prefix + name);
    JointOutcome outcome;
    outcome.name = name;
    outcome.type = object.joints[j].type;
    outcome.min_q = outcome.max_q = object.joints[j].q0;
    result.joints.push_back(outcome);
  }
  for (const char* column : {"f_x", "f_y", "f_z"}) result.series.columns.push_back(column);

  const auto record = [&](const SimTK::State& s) {
    system.realize(s, SimTK::Stage::Acceleration);
    std::vector<double> row{s.getTime()};
    for (size_t k = 0; k < movable.size(); ++k) {
      const int j = movable[k];
      const double q = simbody_object.JointQ(s, j);
      const double u = simbody_object.JointU(s, j);
      const StickSlipFriction* friction = simbody_object.Friction(j);
      row.push_back(q);
      row.push_back(u);
      row.push_back(friction ? friction->FrictionForce(s) : 0.0);
      row.push_back(friction ? friction->SlidingDirection(s) : (u > 0.0) - (u < 0.0));
      JointOutcome& outcome = result.joints[k];
      outcome.final_q = q;
      outcome.final_qdot = u;
      outcome.min_q = std::min(outcome.min_q, q);
      outcome.max_q = std::max(outcome.max_q, q);
      outcome.max_abs_qdot = std::max(outcome.max_abs_qdot, std::abs(u));
    }
    Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
    for (const ScriptedInteractionForce* force : scripted) f_W += force->Force(s);
    row.insert(row.end(), {f_W.x(), f_W.y(), f_W.z()});
    result.series.rows.push_back(std::move(row));
  };

  const auto diverged = [&](const std::string& why) {
    result.status = SimulationStatus::kDiverged;
    result.message = why;
  };

  std::unique_ptr<SimTK::Integrator> integrator = MakeIntegrator(system, settings.integrator);
  SimTK::TimeStepper stepper(system, *integrator);
  try {
    stepper.initialize(state);
    record(integrator->getState());
    const long reports =
        std::lround(std::ceil(settings.duration / settings.report_interval - 1e-9));
    for (long r = 1; r <= reports; ++r) {
      const double t = std::min(settings.duration, r * settings.report_interval);
      stepper.stepTo(t);
      const SimTK::State& now = integrator->getState();
      if (!AllFinite(now.getY())) {
        diverged("non-finite state at t = " + std::to_string(now.getTime()) + " s");
        break;
      }
      record(now);
      if (progress &&
          (std::floor(now.getTime()) > std::floor(now.getTime() - settings.report_interval) ||
           r == reports))
        progress(now.getTime());
      if (system.calcKineticEnergy(now) > kDivergedKineticEnergy) {
        diverged("kinetic energy blew up at t = " + std::to_string(now.getTime()) + " s");
        break;
      }
      if (integrator->getNumStepsTaken() > settings.integrator.max_steps) {
        diverged("step budget of " + std::to_string(settings.integrator.max_steps) +
                 " spent at t = " + std::to_string(now.getTime()) + " s");
        break;
      }
    }
  } catch (const std::exception& e) {
    diverged(std::string("integrator failure: ") + e.what());
  }
  result.end_time = integrator->getTime();
  result.steps = integrator->getNumStepsTaken();
  result.realizations = integrator->getNumRealizations();
  result.events = static_cast<long>(transitions.size());
  for (const FrictionTransition& transition : transitions) {
    for (size_t k = 0; k < movable.size(); ++k) {
      if (movable[k] != transition.joint) continue;
      JointOutcome& outcome = result.joints[k];
      if (transition.to_sliding) {
        ++outcome.breakaways;
        if (!outcome.breakaway_time) outcome.breakaway_time = transition.time;
      } else {
        ++outcome.rests;
      }
    }
  }
  return result;
}

}  // namespace ipsim::world
