#include "robot/sim_backend.h"

#include <cmath>
#include <deque>
#include <stdexcept>

#include <Simbody.h>

#include "sensors/scene_meshes.h"
#include "sensors/simulated_camera.h"
#include "world/simbody_conversions.h"
#include "world/simbody_hand.h"
#include "world/simbody_object.h"
#include "world/stepping.h"
#include "world/urdf_import.h"

namespace ipsim::robot {

namespace {

world::ArticulatedObject LoadArm(const SimRobotDescription& robot) {
  world::ArticulatedObject arm = world::ReadUrdf(robot.arm_urdf);
  arm.X_WR = robot.X_WA;
  const std::vector<int> movable = arm.MovableJoints();
  if (robot.q0.size() != static_cast<Eigen::Index>(movable.size()))
    throw std::invalid_argument("robot.q0: needs " + std::to_string(movable.size()) +
                                " joint angles");
  for (size_t k = 0; k < movable.size(); ++k) arm.joints[movable[k]].q0 = robot.q0[k];
  if (arm.FindLink(robot.flange_link) < 0)
    throw std::invalid_argument("robot.flange_link: no link '" + robot.flange_link + "'");
  if (std::string error = world::Validate(arm); !error.empty())
    throw std::invalid_argument("robot: " + error);
  return arm;
}

/// The arm's mass matrix (its movable joints, in order) at q0 with the hand mounted.
Eigen::MatrixXd ArmMassMatrix(const world::ArticulatedObject& arm,
                              const SimRobotDescription& robot) {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  const world::SimbodyObject arm_body(system, matter, forces, arm, nullptr);
  SimTK::MobilizedBody flange = arm_body.LinkBody(arm.FindLink(robot.flange_link));
  const world::SimbodyHand hand(forces, robot.hand, flange, robot.X_FH, false,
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

}  // namespace

JointImpedanceGains SimBackend::DefaultGains(const Eigen::MatrixXd& M, double omega,
                                             double period) {
  const Eigen::MatrixXd M_inverse = M.inverse();
  const int n = static_cast<int>(M.rows());
  JointImpedanceGains gains;
  gains.period = period;
  gains.stiffness.resize(n);
  gains.damping.resize(n);
  gains.torque_limit = Eigen::VectorXd::Constant(n, 60.0);
  for (int i = 0; i < n; ++i) {
    // The inertia a joint moves while the others are free: the conservative one for the
    // stability of the held damping (see JointImpedanceController::MassMatrix()).
    const double inertia = 1.0 / M_inverse(i, i);
    const double w = std::min(omega, 0.25 / period);  // D period / inertia <= 0.5.
    gains.stiffness[i] = inertia * w * w;
    gains.damping[i] = 2.0 * inertia * w;
  }
  return gains;
}

struct SimBackend::Impl {
  world::ArticulatedObject arm_description;
  SimRobotDescription robot;
  world::SimulationSettings settings;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  std::vector<world::FrictionTransition> transitions;
  std::unique_ptr<world::SimbodyObject> object;
  std::unique_ptr<world::JointRecorder> object_recorder;
  std::unique_ptr<world::SimbodyObject> arm;
  std::unique_ptr<world::SimbodyHand> hand;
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

  // The camera over the object's, the arm's and the hand's meshes (mutable: rendering a frame
  // changes nothing in the simulated world).
  mutable std::unique_ptr<sensors::SimulatedCamera> camera;
  sensors::ObjectRenderScene object_scene;
  sensors::ObjectRenderScene arm_scene;
  std::vector<common::Pose> X_BM_hand;            // Hand meshes in their bodies.
  std::vector<SimTK::MobilizedBody> hand_bodies;  // The body of each hand mesh.

  // The wrist sensor's model, if any, and its latest readings: a tare averages the last
  // kTareReadings, taken at rest, not everything since the previous tare (which would include
  // the loads of a whole interaction).
  static constexpr size_t kTareReadings = 20;
  mutable std::unique_ptr<sensors::ForceTorqueSensor> ft_sensor;
  mutable std::deque<sensors::ForceTorqueReading> ft_recent;

  // The encoders, if modelled: mutable because a reading samples and holds, as the sensor does,
  // while asking for the arm state changes nothing in the simulated world.
  mutable std::unique_ptr<sensors::JointEncoders> encoders;

  /// The wrench the hand exerts on the sensor, in the sensor frame, now.
  void TrueWrench(Eigen::Vector3d* force_S, Eigen::Vector3d* torque_S) const {
    const SimTK::State& state = Now();
    system.realize(state, SimTK::Stage::Acceleration);
    // The flange's reaction on the palm, at the palm's origin, in the world; the sensor reads
    // what the hand exerts on it, the opposite.
    const SimTK::SpatialVec reaction = hand->palm().findMobilizerReactionOnBodyAtMInGround(state);
    const common::Pose X_WH = world::ToPose(hand->palm().getBodyTransform(state));
    *torque_S = -(X_WH.R.transpose() * world::ToEigen(reaction[0]));
    *force_S = -(X_WH.R.transpose() * world::ToEigen(reaction[1]));
  }

  void SetUpCamera(const world::ArticulatedObject& scene_object) {
    const SimCamera& description = *robot.camera;
    object_scene = sensors::MakeObjectRenderScene(scene_object);
    sensors::Appearance metal;
    metal.texture = sensors::RenderMesh::kNone;
    metal.color = Eigen::Vector3f(0.75f, 0.75f, 0.78f);
    arm_scene = sensors::MakeObjectRenderScene(
        arm_description, std::vector<sensors::Appearance>(arm_description.links.size(), metal));
    std::vector<sensors::RenderMesh> meshes = object_scene.meshes;
    meshes.insert(meshes.end(), arm_scene.meshes.begin(), arm_scene.meshes.end());
    // The hand: a white silicone palm and fingers (the RBO Hand 2's colour).
    sensors::Appearance silicone;
    silicone.texture = sensors::RenderMesh::kNone;
    silicone.color = Eigen::Vector3f(0.92f, 0.92f, 0.88f);
    const world::SoftHandDescription& h = robot.hand;
    meshes.push_back(sensors::BoxMesh(h.palm_size, silicone));
    X_BM_hand.push_back(common::Pose{Eigen::Matrix3d::Identity(),
                                     Eigen::Vector3d(0.0, 0.0, -h.palm_size.z() / 2.0)});
    hand_bodies.push_back(hand->palm());
    const Eigen::Matrix3d R_BS =
        Eigen::AngleAxisd(-M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();  // z -> y
    for (size_t i = 0; i < hand->segments().size(); ++i) {
      const bool thumb = static_cast<int>(i) >= h.fingers * h.segments;
      meshes.push_back(sensors::CylinderMesh(h.segment_radius, h.segment_length, 12, silicone));
      X_BM_hand.push_back(common::Pose{
          R_BS, Eigen::Vector3d(0.0, (thumb ? -1.0 : 1.0) * h.segment_length / 2.0, 0.0)});
      hand_bodies.push_back(hand->segments()[i]);
    }
    camera = std::make_unique<sensors::SimulatedCamera>(
        common::CameraCalibration{description.intrinsics, description.X_WC}, std::move(meshes),
        description.noise, description.room);
  }

  std::vector<common::Pose> LinkPoses(const world::SimbodyObject& body,
                                      const world::ArticulatedObject& description) const {
    std::vector<common::Pose> X_WL;
    for (size_t l = 0; l < description.links.size(); ++l)
      X_WL.push_back(world::ToPose(body.LinkBody(static_cast<int>(l)).getBodyTransform(Now())));
    return X_WL;
  }
};

SimBackend::SimBackend(const world::ArticulatedObject& object, const SimRobotDescription& robot,
                       const world::SimulationSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (std::string error = world::ValidateSettings(settings); !error.empty())
    throw std::invalid_argument("simulation." + error);
  s.robot = robot;
  s.settings = settings;
  s.arm_description = LoadArm(robot);
  if (s.robot.gains.stiffness.size() == 0)
    s.robot.gains = DefaultGains(ArmMassMatrix(s.arm_description, robot), 30.0, 0.002);

  s.object =
      std::make_unique<world::SimbodyObject>(s.system, s.matter, s.forces, object, &s.transitions);
  s.object_recorder = std::make_unique<world::JointRecorder>(*s.object);
  s.arm = std::make_unique<world::SimbodyObject>(s.system, s.matter, s.forces, s.arm_description,
                                                 nullptr);
  SimTK::MobilizedBody flange = s.arm->LinkBody(s.arm_description.FindLink(robot.flange_link));
  const Impl* self = &s;
  s.hand = std::make_unique<world::SimbodyHand>(
      s.forces, robot.hand, flange, robot.X_FH, /*free_palm=*/false,
      [self](const SimTK::State& state) { return self->Pressure(state.getTime()); });
  s.hand->AddContactWith(s.forces, *s.object);
  SimTK::Force::Gravity(s.forces, s.matter, world::ToVec3(settings.gravity_W));
  s.controller = std::make_unique<JointImpedanceController>(s.system, s.matter, s.forces, *s.arm,
                                                            s.arm_description.MovableJoints(),
                                                            s.robot.gains, settings.gravity_W);
  s.system.setUseUniformBackground(true);

  SimTK::State state = s.system.realizeTopology();
  s.object->SetInitialState(state);
  s.arm->SetInitialState(state);
  if (s.robot.camera) s.SetUpCamera(object);
  if (s.robot.ft_sensor)
    s.ft_sensor = std::make_unique<sensors::ForceTorqueSensor>(*s.robot.ft_sensor);
  if (s.robot.encoders) {
    if (s.robot.encoders->counts_per_revolution.size() != static_cast<size_t>(s.robot.q0.size()))
      throw std::invalid_argument(
          "robot.encoders: " + std::to_string(s.robot.encoders->counts_per_revolution.size()) +
          " resolutions for " + std::to_string(s.robot.q0.size()) + " arm joints");
    s.encoders = std::make_unique<sensors::JointEncoders>(*s.robot.encoders);
  }
  s.integrator = world::MakeIntegrator(s.system, settings.integrator);
  s.stepper = std::make_unique<SimTK::TimeStepper>(s.system, *s.integrator);
  s.stepper->initialize(state);
}

SimBackend::~SimBackend() = default;

int SimBackend::num_arm_joints() const { return impl_->controller->num_joints(); }

double SimBackend::Now() const { return impl_->Now().getTime(); }

void SimBackend::AdvanceTo(double time) {
  Impl& s = *impl_;
  // A time a rounding error away from a control tick is that tick: CPodes cannot step to a time
  // within its round-off of the tick it just stopped at (it prints "tout too close to t0").
  const double period = s.controller->gains().period;
  const double tick = std::round(time / period) * period;
  if (std::abs(time - tick) < 1e-9) time = tick;
  if (time < Now()) throw std::invalid_argument("AdvanceTo: time runs forwards only");
  if (time == Now()) return;
  try {
    s.stepper->stepTo(time);
  } catch (const std::exception& e) {
    throw BackendError(std::string("simulation failed: ") + e.what());
  }
  const SimTK::Vector& y = s.Now().getY();
  for (int i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      throw BackendError("simulation diverged: non-finite state at t = " +
                         std::to_string(s.Now().getTime()) + " s");
  // Nothing in a robot's workspace moves with more than a kilojoule: the control loop or the
  // contact has gone unstable.
  if (s.system.calcKineticEnergy(s.Now()) > 1e3)
    throw BackendError("simulation diverged: kinetic energy blew up at t = " +
                       std::to_string(s.Now().getTime()) + " s");
  if (s.integrator->getNumStepsTaken() > s.settings.integrator.max_steps)
    throw BackendError("simulation diverged: step budget spent at t = " +
                       std::to_string(s.Now().getTime()) + " s");
}

common::ArmState SimBackend::GetArmState() const {
  const SimTK::State& state = impl_->Now();
  common::ArmState arm;
  arm.time = state.getTime();
  arm.q = impl_->controller->JointPositions(state);
  arm.qdot = impl_->controller->JointVelocities(state);
  arm.torque = impl_->controller->CommandedTorque(state);
  if (impl_->encoders) {
    const sensors::JointEncoderReading reading = impl_->encoders->Read(arm.q, arm.time);
    arm.q = reading.position;
    arm.qdot = reading.velocity;
  }
  return arm;
}

void SimBackend::CommandArm(const common::ArmCommand& command) {
  Impl& s = *impl_;
  s.controller->SetTarget(s.stepper->updIntegrator().updAdvancedState(), command.q_desired,
                          command.qdot_desired);
}

void SimBackend::CommandHand(double pressure) {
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

common::Wrench SimBackend::GetWristWrench() const {
  const Impl& s = *impl_;
  common::Wrench wrench;
  wrench.time = Now();
  s.TrueWrench(&wrench.force_S, &wrench.torque_S);
  if (!s.ft_sensor) return wrench;
  const sensors::ForceTorqueReading reading =
      s.ft_sensor->Read(wrench.force_S, wrench.torque_S, wrench.time);
  s.ft_recent.push_back(reading);
  if (s.ft_recent.size() > Impl::kTareReadings) s.ft_recent.pop_front();
  if (!reading.valid) throw BackendError("wrist sensor: invalid reading (non-finite wrench)");
  wrench.force_S = reading.force_N;
  wrench.torque_S = reading.torque_Nm;
  return wrench;
}

void SimBackend::TareWristSensor() {
  Impl& s = *impl_;
  if (!s.ft_sensor) return;  // The ideal sensor has no offset.
  if (s.ft_recent.empty()) GetWristWrench();
  s.ft_sensor->Tare({s.ft_recent.begin(), s.ft_recent.end()});
  s.ft_recent.clear();
}

std::optional<common::RgbdFrame> SimBackend::GetRgbdFrame() const {
  const Impl& s = *impl_;
  if (!s.camera) return std::nullopt;
  std::vector<common::Pose> X_WM =
      s.object_scene.MeshPoses(s.LinkPoses(*s.object, s.object->object()));
  const std::vector<common::Pose> arm_poses =
      s.arm_scene.MeshPoses(s.LinkPoses(*s.arm, s.arm_description));
  X_WM.insert(X_WM.end(), arm_poses.begin(), arm_poses.end());
  for (size_t i = 0; i < s.hand_bodies.size(); ++i)
    X_WM.push_back(world::ToPose(s.hand_bodies[i].getBodyTransform(s.Now())) * s.X_BM_hand[i]);
  return s.camera->Render(Now(), X_WM);
}

std::optional<common::CameraCalibration> SimBackend::GetCameraCalibration() const {
  const std::optional<SimCamera>& camera = impl_->robot.camera;
  if (!camera) return std::nullopt;
  return common::CameraCalibration{camera->intrinsics, camera->X_WC};
}

double SimBackend::ObjectJointQ(int joint_index) const {
  return impl_->object->JointQ(impl_->Now(), joint_index);
}

double SimBackend::ObjectJointQdot(int joint_index) const {
  return impl_->object->JointU(impl_->Now(), joint_index);
}

std::vector<std::string> SimBackend::ObjectColumns() const {
  std::vector<std::string> columns;
  impl_->object_recorder->AppendColumns(&columns);
  return columns;
}

void SimBackend::SampleObject(std::vector<double>* row) {
  const SimTK::State& state = impl_->Now();
  impl_->system.realize(state, SimTK::Stage::Acceleration);
  impl_->object_recorder->Sample(state, row);
}

std::vector<world::JointOutcome> SimBackend::ObjectOutcomes() const {
  return impl_->object_recorder->Finish(impl_->transitions);
}

common::Pose SimBackend::HandPose() const {
  return world::ToPose(impl_->hand->palm().getBodyTransform(impl_->Now()));
}

double SimBackend::HandMass() const {
  const SimTK::State& state = impl_->Now();
  double mass = impl_->hand->palm().getBodyMass(state);
  for (const SimTK::MobilizedBody& segment : impl_->hand->segments())
    mass += segment.getBodyMass(state);
  return mass;
}

const JointImpedanceGains& SimBackend::gains() const { return impl_->controller->gains(); }

long SimBackend::steps() const { return impl_->integrator->getNumStepsTaken(); }

long SimBackend::realizations() const { return impl_->integrator->getNumRealizations(); }

}  // namespace ipsim::robot
