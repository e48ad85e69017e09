#include "world/joint_impedance_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Simbody.h>

#include "world/simbody_object.h"

namespace ipsim::world {

namespace {

SimTK::Vector ToSimTK(const Eigen::VectorXd& v) {
  SimTK::Vector out(static_cast<int>(v.size()));
  for (int i = 0; i < v.size(); ++i) out[i] = v[i];
  return out;
}

Eigen::VectorXd ToEigen(const SimTK::Vector& v) {
  Eigen::VectorXd out(v.size());
  for (int i = 0; i < v.size(); ++i) out[i] = v[i];
  return out;
}

}  // namespace

struct JointImpedanceController::Shared {
  const SimTK::MultibodySystem* system = nullptr;
  const SimTK::SimbodyMatterSubsystem* matter = nullptr;
  const SimTK::GeneralForceSubsystem* forces = nullptr;
  std::vector<int> joint_indices;
  std::vector<SimTK::MobilizedBody> mobods;  // The child body of each controlled joint.
  Gains gains;
  SimTK::Vec3 gravity_G;
  SimTK::Vector default_q_desired;  // Each joint's q0.

  // Discrete state variables of the force subsystem, allocated with its topology. Only the held
  // torques invalidate the dynamics; the rest is read by ticks and callers alone, so changing it
  // leaves every integrator's continuous trajectory untouched.
  mutable SimTK::DiscreteVariableIndex torque_index;        // Vector, Stage::Dynamics.
  mutable SimTK::DiscreteVariableIndex sample_time_index;   // Real, Stage::Report.
  mutable SimTK::DiscreteVariableIndex q_desired_index;     // Vector, Stage::Report.
  mutable SimTK::DiscreteVariableIndex qdot_desired_index;  // Vector, Stage::Report.

  int size() const { return static_cast<int>(joint_indices.size()); }

  void Allocate(SimTK::State& state) const {
    const SimTK::Vector zero(size(), 0.0);
    torque_index = forces->allocateDiscreteVariable(state, SimTK::Stage::Dynamics,
                                                    new SimTK::Value<SimTK::Vector>(zero));
    sample_time_index = forces->allocateDiscreteVariable(
        state, SimTK::Stage::Report,
        new SimTK::Value<SimTK::Real>(-std::numeric_limits<double>::infinity()));
    q_desired_index = forces->allocateDiscreteVariable(
        state, SimTK::Stage::Report, new SimTK::Value<SimTK::Vector>(default_q_desired));
    qdot_desired_index = forces->allocateDiscreteVariable(state, SimTK::Stage::Report,
                                                          new SimTK::Value<SimTK::Vector>(zero));
  }

  template <typename T>
  const T& Get(const SimTK::State& state, SimTK::DiscreteVariableIndex index) const {
    return SimTK::Value<T>::downcast(forces->getDiscreteVariable(state, index)).get();
  }
  template <typename T>
  T& Upd(SimTK::State& state, SimTK::DiscreteVariableIndex index) const {
    return SimTK::Value<T>::updDowncast(forces->updDiscreteVariable(state, index)).upd();
  }

  double Q(const SimTK::State& state, int i) const {
    return mobods[i].getOneQ(state, SimTK::MobilizerQIndex(0));
  }
  double U(const SimTK::State& state, int i) const {
    return mobods[i].getOneU(state, SimTK::MobilizerUIndex(0));
  }

  /// The generalized forces (all mobilities) that cancel gravity; requires Stage::Position.
  /// Gravity on a body is m g at its mass centre; J^T maps these spatial forces to generalized
  /// forces in O(n) without forming J. Unlike inverse dynamics at zero udot, this excludes the
  /// velocity-dependent (Coriolis, gyroscopic) terms, which a gravity compensator must not add.
  SimTK::Vector GravityCompensation(const SimTK::State& state) const {
    const int num_bodies = matter->getNumBodies();
    SimTK::Vector_<SimTK::SpatialVec> F_gravity(num_bodies, SimTK::SpatialVec(SimTK::Vec3(0.0)));
    for (SimTK::MobilizedBodyIndex b(1); b < num_bodies; ++b) {
      const SimTK::MobilizedBody& body = matter->getMobilizedBody(b);
      const SimTK::Vec3 f_G = body.getBodyMass(state) * gravity_G;
      // Moment about the body origin of the weight at the mass centre, both in ground.
      const SimTK::Vec3 p_BoBcm_G =
          body.getBodyRotation(state) * body.getBodyMassCenterStation(state);
      F_gravity[b] = SimTK::SpatialVec(p_BoBcm_G % f_G, f_G);
    }
    SimTK::Vector f_gravity;
    matter->multiplyBySystemJacobianTranspose(state, F_gravity, f_gravity);
    return -f_gravity;
  }

  /// A control tick: the law of the class comment on the sampled `state`, held from now on.
  void Sample(SimTK::State& state) const {
    system->realize(state, SimTK::Stage::Velocity);
    const SimTK::Vector& q_desired = Get<SimTK::Vector>(state, q_desired_index);
    const SimTK::Vector& qdot_desired = Get<SimTK::Vector>(state, qdot_desired_index);
    SimTK::Vector g;
    if (gains.gravity_compensation) g = GravityCompensation(state);
    SimTK::Vector tau(size());
    for (int i = 0; i < size(); ++i) {
      double t = gains.stiffness[i] * (q_desired[i] - Q(state, i)) +
                 gains.damping[i] * (qdot_desired[i] - U(state, i));
      if (gains.gravity_compensation) t += g[mobods[i].getFirstUIndex(state)];
      const double limit = gains.torque_limit[i];
      tau[i] = std::clamp(t, -limit, limit);
    }
    Upd<SimTK::Vector>(state, torque_index) = tau;
    Upd<SimTK::Real>(state, sample_time_index) = state.getTime();
  }
};

namespace {

using Shared = JointImpedanceController::Shared;

/// Applies the held torques; owns the controller's discrete state.
class HeldTorqueForce : public SimTK::Force::Custom::Implementation {
 public:
  explicit HeldTorqueForce(std::shared_ptr<const Shared> shared) : shared_(std::move(shared)) {}

  void realizeTopology(SimTK::State& state) const override { shared_->Allocate(state); }

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector& mobility_forces) const override {
    const SimTK::Vector& tau = shared_->Get<SimTK::Vector>(state, shared_->torque_index);
    for (int i = 0; i < shared_->size(); ++i)
      shared_->mobods[i].applyOneMobilityForce(state, SimTK::MobilizerUIndex(0), tau[i],
                                               mobility_forces);
  }

  // A sampled-data controller stores and releases energy on its own schedule; it has no
  // potential whose sum with the kinetic energy would be conserved.
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0.0; }

 private:
  std::shared_ptr<const Shared> shared_;
};

/// The control ticks, at every multiple of the period.
class ControlTick : public SimTK::PeriodicEventHandler {
 public:
  explicit ControlTick(std::shared_ptr<const Shared> shared)
      : SimTK::PeriodicEventHandler(shared->gains.period), shared_(std::move(shared)) {}

  void handleEvent(SimTK::State& state, SimTK::Real, bool& should_terminate) const override {
    should_terminate = false;
    shared_->Sample(state);
  }

 private:
  std::shared_ptr<const Shared> shared_;
};

}  // namespace

JointImpedanceController::JointImpedanceController(SimTK::MultibodySystem& system,
                                                   SimTK::SimbodyMatterSubsystem& matter,
                                                   SimTK::GeneralForceSubsystem& forces,
                                                   const SimbodyObject& arm,
                                                   std::vector<int> joint_indices, Gains gains,
                                                   const Eigen::Vector3d& gravity_W)
    : shared_(std::make_shared<Shared>()) {
  const ArticulatedObject& object = arm.object();
  const std::vector<int> movable = object.MovableJoints();
  const std::string where = "joint impedance controller of '" + object.name + "': ";
  for (size_t i = 0; i < joint_indices.size(); ++i) {
    const int j = joint_indices[i];
    if (std::find(movable.begin(), movable.end(), j) == movable.end())
      throw std::invalid_argument(where + "joint_indices[" + std::to_string(i) +
                                  "]: " + std::to_string(j) + " is not a movable joint");
    if (std::find(joint_indices.begin(), joint_indices.begin() + i, j) != joint_indices.begin() + i)
      throw std::invalid_argument(where + "joint_indices[" + std::to_string(i) + "]: joint " +
                                  std::to_string(j) + " repeated");
  }
  if (std::string error = Validate(gains, static_cast<int>(joint_indices.size())); !error.empty())
    throw std::invalid_argument(where + error);
  if (!gravity_W.allFinite()) throw std::invalid_argument(where + "gravity: not finite");

  Shared& shared = *shared_;
  shared.system = &system;
  shared.matter = &matter;
  shared.forces = &forces;
  shared.default_q_desired.resize(static_cast<int>(joint_indices.size()));
  for (size_t i = 0; i < joint_indices.size(); ++i) {
    const Joint& joint = object.joints[joint_indices[i]];
    shared.mobods.push_back(arm.LinkBody(object.FindLink(joint.child)));
    shared.default_q_desired[static_cast<int>(i)] = joint.q0;
  }
  shared.joint_indices = std::move(joint_indices);
  shared.gains = std::move(gains);
  shared.gravity_G = SimTK::Vec3(gravity_W.x(), gravity_W.y(), gravity_W.z());
  SimTK::Force::Custom(forces, new HeldTorqueForce(shared_));  // `forces` owns the element.
  system.addEventHandler(new ControlTick(shared_));            // `system` owns the handler.
}

const std::vector<int>& JointImpedanceController::joint_indices() const {
  return shared_->joint_indices;
}

const JointImpedanceGains& JointImpedanceController::gains() const { return shared_->gains; }

void JointImpedanceController::SetTarget(SimTK::State& state, const Eigen::VectorXd& q_desired,
                                         const Eigen::VectorXd& qdot_desired) const {
  const int n = num_joints();
  if (q_desired.size() != n || qdot_desired.size() != n)
    throw std::invalid_argument("SetTarget: expected " + std::to_string(n) +
                                " entries, got q_desired " + std::to_string(q_desired.size()) +
                                " and qdot_desired " + std::to_string(qdot_desired.size()));
  if (!q_desired.allFinite() || !qdot_desired.allFinite())
    throw std::invalid_argument("SetTarget: target not finite");
  shared_->Upd<SimTK::Vector>(state, shared_->q_desired_index) = ToSimTK(q_desired);
  shared_->Upd<SimTK::Vector>(state, shared_->qdot_desired_index) = ToSimTK(qdot_desired);
}

void JointImpedanceController::InitializeTargetsToCurrent(SimTK::State& state) const {
  SetTarget(state, JointPositions(state), Eigen::VectorXd::Zero(num_joints()));
}

void JointImpedanceController::Sample(SimTK::State& state) const { shared_->Sample(state); }

Eigen::VectorXd JointImpedanceController::TargetPosition(const SimTK::State& state) const {
  return ToEigen(shared_->Get<SimTK::Vector>(state, shared_->q_desired_index));
}

Eigen::VectorXd JointImpedanceController::TargetVelocity(const SimTK::State& state) const {
  return ToEigen(shared_->Get<SimTK::Vector>(state, shared_->qdot_desired_index));
}

Eigen::VectorXd JointImpedanceController::CommandedTorque(const SimTK::State& state) const {
  return ToEigen(shared_->Get<SimTK::Vector>(state, shared_->torque_index));
}

double JointImpedanceController::SampleTime(const SimTK::State& state) const {
  return shared_->Get<SimTK::Real>(state, shared_->sample_time_index);
}

Eigen::VectorXd JointImpedanceController::JointPositions(const SimTK::State& state) const {
  Eigen::VectorXd q(num_joints());
  for (int i = 0; i < num_joints(); ++i) q[i] = shared_->Q(state, i);
  return q;
}

Eigen::VectorXd JointImpedanceController::JointVelocities(const SimTK::State& state) const {
  Eigen::VectorXd u(num_joints());
  for (int i = 0; i < num_joints(); ++i) u[i] = shared_->U(state, i);
  return u;
}

Eigen::VectorXd JointImpedanceController::GravityTorque(const SimTK::State& state) const {
  shared_->system->realize(state, SimTK::Stage::Position);
  const SimTK::Vector g = shared_->GravityCompensation(state);
  Eigen::VectorXd out(num_joints());
  for (int i = 0; i < num_joints(); ++i) out[i] = g[shared_->mobods[i].getFirstUIndex(state)];
  return out;
}

Eigen::MatrixXd JointImpedanceController::MassMatrix(const SimTK::State& state) const {
  shared_->system->realize(state, SimTK::Stage::Position);
  SimTK::Matrix M;
  shared_->matter->calcM(state, M);
  const int n = num_joints();
  std::vector<int> u(n);
  for (int i = 0; i < n; ++i) u[i] = shared_->mobods[i].getFirstUIndex(state);
  Eigen::MatrixXd out(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out(i, j) = M(u[i], u[j]);
  return out;
}

}  // namespace ipsim::world
