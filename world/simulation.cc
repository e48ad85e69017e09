#include "world/simulation.h"

#include <cmath>
#include <memory>
#include <stdexcept>

#include <Simbody.h>

#include "world/simbody_conversions.h"
#include "world/simbody_object.h"
#include "world/stepping.h"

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
    case IntegratorType::kSundialsCvode:
      return "cvode";
    case IntegratorType::kImplicitEuler:
      return "implicit-euler";
  }
  return "unknown";
}

std::vector<std::pair<std::string, IntegratorType>> IntegratorTypeNames() {
  std::vector<std::pair<std::string, IntegratorType>> names;
  for (IntegratorType type :
       {IntegratorType::kCpodes, IntegratorType::kRungeKuttaMerson, IntegratorType::kRungeKutta3,
        IntegratorType::kRungeKuttaFeldberg, IntegratorType::kSemiExplicitEuler2,
        IntegratorType::kVerlet, IntegratorType::kSundialsCvode, IntegratorType::kImplicitEuler})
    names.emplace_back(ToString(type), type);
  return names;
}

bool ParseIntegratorType(const std::string& name, IntegratorType* type) {
  for (IntegratorType candidate :
       {IntegratorType::kCpodes, IntegratorType::kRungeKuttaMerson, IntegratorType::kRungeKutta3,
        IntegratorType::kRungeKuttaFeldberg, IntegratorType::kSemiExplicitEuler2,
        IntegratorType::kVerlet, IntegratorType::kSundialsCvode, IntegratorType::kImplicitEuler}) {
    if (name == ToString(candidate)) {
      *type = candidate;
      return true;
    }
  }
  return false;
}

namespace {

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

}  // namespace

namespace {

/// The Simbody system of an object under scripted interactions, from rest.
struct ScriptedWorld {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<FrictionTransition> transitions;
  std::unique_ptr<SimbodyObject> simbody_object;
  std::vector<const ScriptedInteractionForce*> scripted;
  SimTK::State initial;
  std::unique_ptr<JointRecorder> joints;
  std::unique_ptr<CheckedStepper> stepper;  // Only for a step-by-step simulation.
  SimulationSettings settings;
  std::string divergence;

  ScriptedWorld(const ArticulatedObject& object, const std::vector<Interaction>& interactions,
                const SimulationSettings& simulation_settings)
      : settings(simulation_settings) {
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
    simbody_object = std::make_unique<SimbodyObject>(system, matter, forces, object, &transitions);
    SimTK::Force::Gravity(forces, matter, ToVec3(settings.gravity_W));
    for (const Interaction& interaction : interactions) {
      auto* force = new ScriptedInteractionForce(
          interaction, simbody_object->LinkBody(object.FindLink(InteractionLink(interaction))));
      SimTK::Force::Custom(forces, force);  // The force subsystem owns `force`.
      scripted.push_back(force);
    }
    system.setUseUniformBackground(true);
    initial = system.realizeTopology();
    simbody_object->SetInitialState(initial);
    joints = std::make_unique<JointRecorder>(*simbody_object);
  }

  const SimTK::State& Now() const { return stepper ? stepper->state() : initial; }

  std::vector<std::string> Columns() const {
    std::vector<std::string> columns{"t"};
    joints->AppendColumns(&columns);
    for (const char* column : {"f_x", "f_y", "f_z"}) columns.push_back(column);
    return columns;
  }

  std::vector<double> Row(const SimTK::State& s) {
    system.realize(s, SimTK::Stage::Acceleration);
    std::vector<double> row{s.getTime()};
    joints->Sample(s, &row);
    Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
    for (const ScriptedInteractionForce* force : scripted) f_W += force->Force(s);
    row.insert(row.end(), {f_W.x(), f_W.y(), f_W.z()});
    return row;
  }
};

}  // namespace

struct ScriptedSimulation::Impl : ScriptedWorld {
  using ScriptedWorld::ScriptedWorld;
};

ScriptedSimulation::ScriptedSimulation(const ArticulatedObject& object,
                                       const std::vector<Interaction>& interactions,
                                       const SimulationSettings& settings)
    : impl_(std::make_unique<Impl>(object, interactions, settings)) {
  // The integrator's initialization realizes the initial state, as Simulate() does before it
  // records its first row.
  try {
    impl_->stepper =
        std::make_unique<CheckedStepper>(impl_->system, impl_->initial, impl_->settings.integrator);
  } catch (const std::exception& e) {
    impl_->divergence = std::string("integrator failure: ") + e.what();
  }
}

ScriptedSimulation::~ScriptedSimulation() = default;

double ScriptedSimulation::Now() const { return impl_->Now().getTime(); }

std::string ScriptedSimulation::AdvanceTo(double time) {
  Impl& s = *impl_;
  if (!s.divergence.empty()) return s.divergence;
  if (time < Now()) throw std::invalid_argument("AdvanceTo: time runs forwards only");
  if (time == Now()) return "";
  if (const std::optional<CheckedStepper::Divergence> divergence = s.stepper->StepTo(time))
    s.divergence = divergence->message;
  return s.divergence;
}

std::vector<std::string> ScriptedSimulation::Columns() const { return impl_->Columns(); }

std::vector<double> ScriptedSimulation::SampleRow() { return impl_->Row(impl_->Now()); }

std::vector<common::Pose> ScriptedSimulation::LinkPosesNow() const {
  const Impl& s = *impl_;
  s.system.realize(s.Now(), SimTK::Stage::Position);
  std::vector<common::Pose> X_WL;
  for (size_t l = 0; l < s.simbody_object->object().links.size(); ++l)
    X_WL.push_back(
        ToPose(s.simbody_object->LinkBody(static_cast<int>(l)).getBodyTransform(s.Now())));
  return X_WL;
}

SimulationResult ScriptedSimulation::Outcome() const {
  const Impl& s = *impl_;
  SimulationResult result;
  if (!s.divergence.empty()) {
    result.status = SimulationStatus::kDiverged;
    result.message = s.divergence;
  }
  result.end_time = Now();
  result.steps = s.stepper ? s.stepper->steps() : 0;
  result.realizations = s.stepper ? s.stepper->realizations() : 0;
  result.events = static_cast<long>(s.transitions.size());
  result.joints = s.joints->Finish(s.transitions);
  return result;
}

SimulationResult Simulate(const ArticulatedObject& object,
                          const std::vector<Interaction>& interactions,
                          const SimulationSettings& settings, const ProgressCallback& progress) {
  ScriptedWorld world(object, interactions, settings);
  SimulationResult result;
  result.series.columns = world.Columns();
  const auto record = [&](const SimTK::State& s) { result.series.rows.push_back(world.Row(s)); };
  CopyOutcome(StepAndRecord(world.system, world.initial, settings, record, progress), &result);
  result.events = static_cast<long>(world.transitions.size());
  result.joints = world.joints->Finish(world.transitions);
  return result;
}

}  // namespace ipsim::world
