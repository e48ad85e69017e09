#include "world/robot_simulation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Simbody.h>

#include "world/joint_impedance_controller.h"
#include "world/simbody_conversions.h"
#include "world/simbody_hand.h"
#include "world/simbody_object.h"
#include "world/stepping.h"

namespace ipsim::world {

namespace {

/// The robot's arm must be valid and carry its flange link.
void CheckRobot(const SimulatedRobot& robot) {
  if (robot.arm.FindLink(robot.flange_link) < 0)
    throw std::invalid_argument("robot.flange_link: no link '" + robot.flange_link + "'");
  if (std::string error = Validate(robot.arm); !error.empty())
    throw std::invalid_argument("robot: " + error);
}

}  // namespace

Eigen::MatrixXd ArmMassMatrix(const SimulatedRobot& robot) {
  CheckRobot(robot);
  const ArticulatedObject& arm = robot.arm;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  const SimbodyObject arm_body(system, matter, forces, arm, nullptr);
  SimTK::MobilizedBody flange = arm_body.LinkBody(arm.FindLink(robot.flange_link));
  const SimbodyHand hand(forces, robot.hand, flange, robot.X_FH, false,
                         [](const SimTK::State&) { return 0.0; });
  SimTK::State state = system.realizeTopology();
  arm_body.SetInitialState(state);
  system.realize(state, SimTK::Stage::Position);
  SimTK::Matrix M;
  matter.calcM(state, M);
  const std::vector<int> movable = arm.MovableJoints();
  std::vector<int> u_index;
  for (int j : movable) {
    const SimTK::MobilizedBody& body = arm_body.LinkBody(arm.FindLink(arm.joints[j].child));
    u_index.push_back(body.getFirstUIndex(state));
  }
  Eigen::MatrixXd block(movable.size(), movable.size());
  for (size_t r = 0; r < movable.size(); ++r)
    for (size_t c = 0; c < movable.size(); ++c) block(r, c) = M(u_index[r], u_index[c]);
  return block;
}

struct RobotSimulation::Impl {
  SimulatedRobot robot;
  SimulationSettings settings;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<FrictionTransition> transitions;
  std::unique_ptr<SimbodyObject> object;
  std::unique_ptr<JointRecorder> object_recorder;
  std::unique_ptr<SimbodyObject> arm;
  std::unique_ptr<SimbodyHand> hand;
  std::unique_ptr<JointImpedanceController> controller;
  std::unique_ptr<SimTK::Integrator> integrator;
  std::unique_ptr<SimTK::TimeStepper> stepper;

  // The pneumatic pressure: it relaxes from `from` towards `commanded` since `since`.
  double pressure_commanded = 0.0;
  double pressure_from = 0.0;
  double pressure_since = 0.0;

  double Pressure(double t) const {
    const double tau = robot.pressure_time_constant;
    if (tau <= 0.0) return pressure_commanded;
    return pressure_commanded +
           (pressure_from - pressure_commanded) * std::exp(-(t - pressure_since) / tau);
  }

  const SimTK::State& Now() const { return integrator->getState(); }

  static std::vector<common::Pose> LinkPoses(const SimbodyObject& body, const SimTK::State& state) {
    std::vector<common::Pose> X_WL;
    for (size_t l = 0; l < body.object().links.size(); ++l)
      X_WL.push_back(ToPose(body.LinkBody(static_cast<int>(l)).getBodyTransform(state)));
    return X_WL;
  }
};

RobotSimulation::RobotSimulation(const ArticulatedObject& object, const SimulatedRobot& robot,
                                 const SimulationSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (std::string error = ValidateSettings(settings); !error.empty())
    throw std::invalid_argument("simulation." + error);
  CheckRobot(robot);
  s.robot = robot;
  s.settings = settings;

  s.object = std::make_unique<SimbodyObject>(s.system, s.matter, s.forces, object, &s.transitions);
  s.object_recorder = std::make_unique<JointRecorder>(*s.object);
  s.arm = std::make_unique<SimbodyObject>(s.system, s.matter, s.forces, s.robot.arm, nullptr);
  SimTK::MobilizedBody flange = s.arm->LinkBody(s.robot.arm.FindLink(robot.flange_link));
  const Impl* self = &s;
  s.hand = std::make_unique<SimbodyHand>(
      s.forces, robot.hand, flange, robot.X_FH, /*free_palm=*/false,
      [self](const SimTK::State& state) { return self->Pressure(state.getTime()); });
  s.hand->AddContactWith(s.forces, *s.object);
  SimTK::Force::Gravity(s.forces, s.matter, ToVec3(settings.gravity_W));
  s.controller = std::make_unique<JointImpedanceController>(s.system, s.matter, s.forces, *s.arm,
                                                            s.robot.arm.MovableJoints(),
                                                            s.robot.gains, settings.gravity_W);
  s.system.setUseUniformBackground(true);

  SimTK::State state = s.system.realizeTopology();
  s.object->SetInitialState(state);
  s.arm->SetInitialState(state);
  s.integrator = MakeIntegrator(s.system, settings.integrator);
  s.stepper = std::make_unique<SimTK::TimeStepper>(s.system, *s.integrator);
  s.stepper->initialize(state);
}

RobotSimulation::~RobotSimulation() = default;

double RobotSimulation::Now() const { return impl_->Now().getTime(); }

std::string RobotSimulation::AdvanceTo(double time) {
  Impl& s = *impl_;
  // A time a rounding error away from a control tick is that tick: CPodes cannot step to a time
  // within its round-off of the tick it just stopped at (it prints "tout too close to t0").
  const double period = s.controller->gains().period;
  const double tick = std::round(time / period) * period;
  if (std::abs(time - tick) < 1e-9) time = tick;
  if (time < Now()) throw std::invalid_argument("AdvanceTo: time runs forwards only");
  if (time == Now()) return "";
  try {
    s.stepper->stepTo(time);
  } catch (const std::exception& e) {
    return std::string("simulation failed: ") + e.what();
  }
  const SimTK::Vector& y = s.Now().getY();
  for (int i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      return "simulation diverged: non-finite state at t = " + std::to_string(s.Now().getTime()) +
             " s";
  // Nothing in a robot's workspace moves with more than a kilojoule: the control loop or the
  // contact has gone unstable.
  if (s.system.calcKineticEnergy(s.Now()) > 1e3)
    return "simulation diverged: kinetic energy blew up at t = " +
           std::to_string(s.Now().getTime()) + " s";
  if (s.integrator->getNumStepsTaken() > s.settings.integrator.max_steps)
    return "simulation diverged: step budget spent at t = " + std::to_string(s.Now().getTime()) +
           " s";
  return "";
}

int RobotSimulation::num_arm_joints() const { return impl_->controller->num_joints(); }

Eigen::VectorXd RobotSimulation::ArmPositions() const {
  return impl_->controller->JointPositions(impl_->Now());
}

Eigen::VectorXd RobotSimulation::ArmVelocities() const {
  return impl_->controller->JointVelocities(impl_->Now());
}

Eigen::VectorXd RobotSimulation::ArmTorques() const {
  return impl_->controller->CommandedTorque(impl_->Now());
}

void RobotSimulation::SetArmTarget(const Eigen::VectorXd& q_desired,
                                   const Eigen::VectorXd& qdot_desired) {
  Impl& s = *impl_;
  s.controller->SetTarget(s.stepper->updIntegrator().updAdvancedState(), q_desired, qdot_desired);
}

void RobotSimulation::SetHandPressure(double pressure) {
  Impl& s = *impl_;
  if (!std::isfinite(pressure)) throw std::invalid_argument("CommandHand: pressure not finite");
  pressure = std::clamp(pressure, 0.0, 1.0);
  if (pressure == s.pressure_commanded) return;
  const double t = Now();
  s.pressure_from = s.Pressure(t);
  s.pressure_since = t;
  s.pressure_commanded = pressure;
  // The finger torques now follow a different function of time: restart the integrator from the
  // current state, as after any discontinuity.
  const SimTK::State state = s.Now();
  s.stepper->initialize(state);
}

common::Wrench RobotSimulation::WristWrench() const {
  const Impl& s = *impl_;
  const SimTK::State& state = s.Now();
  s.system.realize(state, SimTK::Stage::Acceleration);
  // The flange's reaction on the palm, at the palm's origin, in the world; the sensor reads what
  // the hand exerts on it, the opposite.
  const SimTK::SpatialVec reaction = s.hand->palm().findMobilizerReactionOnBodyAtMInGround(state);
  const common::Pose X_WH = ToPose(s.hand->palm().getBodyTransform(state));
  common::Wrench wrench;
  wrench.time = state.getTime();
  wrench.torque_S = -(X_WH.R.transpose() * ToEigen(reaction[0]));
  wrench.force_S = -(X_WH.R.transpose() * ToEigen(reaction[1]));
  return wrench;
}

std::vector<common::Pose> RobotSimulation::ObjectLinkPoses() const {
  return Impl::LinkPoses(*impl_->object, impl_->Now());
}

std::vector<common::Pose> RobotSimulation::ArmLinkPoses() const {
  return Impl::LinkPoses(*impl_->arm, impl_->Now());
}

std::vector<common::Pose> RobotSimulation::HandBodyPoses() const {
  const SimTK::State& state = impl_->Now();
  std::vector<common::Pose> X_WB{ToPose(impl_->hand->palm().getBodyTransform(state))};
  for (const SimTK::MobilizedBody& segment : impl_->hand->segments())
    X_WB.push_back(ToPose(segment.getBodyTransform(state)));
  return X_WB;
}

common::Pose RobotSimulation::HandPose() const {
  return ToPose(impl_->hand->palm().getBodyTransform(impl_->Now()));
}

double RobotSimulation::HandMass() const {
  const SimTK::State& state = impl_->Now();
  double mass = impl_->hand->palm().getBodyMass(state);
  for (const SimTK::MobilizedBody& segment : impl_->hand->segments())
    mass += segment.getBodyMass(state);
  return mass;
}

double RobotSimulation::ObjectJointQ(int joint_index) const {
  return impl_->object->JointQ(impl_->Now(), joint_index);
}

double RobotSimulation::ObjectJointQdot(int joint_index) const {
  return impl_->object->JointU(impl_->Now(), joint_index);
}

std::vector<std::string> RobotSimulation::ObjectColumns() const {
  std::vector<std::string> columns;
  impl_->object_recorder->AppendColumns(&columns);
  return columns;
}

void RobotSimulation::SampleObject(std::vector<double>* row) {
  const SimTK::State& state = impl_->Now();
  impl_->system.realize(state, SimTK::Stage::Acceleration);
  impl_->object_recorder->Sample(state, row);
}

std::vector<JointOutcome> RobotSimulation::ObjectOutcomes() const {
  return impl_->object_recorder->Finish(impl_->transitions);
}

const ArticulatedObject& RobotSimulation::arm() const { return impl_->robot.arm; }

const JointImpedanceGains& RobotSimulation::gains() const { return impl_->controller->gains(); }

long RobotSimulation::steps() const { return impl_->integrator->getNumStepsTaken(); }

long RobotSimulation::realizations() const { return impl_->integrator->getNumRealizations(); }

}  // namespace ipsim::world
