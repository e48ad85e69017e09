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
  }
  return "unknown";
}

std::vector<std::pair<std::string, IntegratorType>> IntegratorTypeNames() {
  std::vector<std::pair<std::string, IntegratorType>> names;
  for (IntegratorType type : {IntegratorType::kCpodes, IntegratorType::kRungeKuttaMerson,
                              IntegratorType::kRungeKutta3, IntegratorType::kRungeKuttaFeldberg,
                              IntegratorType::kSemiExplicitEuler2, IntegratorType::kVerlet})
    names.emplace_back(ToString(type), type);
  return names;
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

  SimulationResult result;
  JointRecorder joints(simbody_object);
  result.series.columns.push_back("t");
  joints.AppendColumns(&result.series.columns);
  for (const char* column : {"f_x", "f_y", "f_z"}) result.series.columns.push_back(column);

  const auto record = [&](const SimTK::State& s) {
    system.realize(s, SimTK::Stage::Acceleration);
    std::vector<double> row{s.getTime()};
    joints.Sample(s, &row);
    Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
    for (const ScriptedInteractionForce* force : scripted) f_W += force->Force(s);
    row.insert(row.end(), {f_W.x(), f_W.y(), f_W.z()});
    result.series.rows.push_back(std::move(row));
  };

  CopyOutcome(StepAndRecord(system, state, settings, record, progress), &result);
  result.events = static_cast<long>(transitions.size());
  result.joints = joints.Finish(transitions);
  return result;
}

}  // namespace ipsim::world
