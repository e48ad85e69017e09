#include "robot/sim_backend.h"

#include <cmath>
#include <deque>
#include <stdexcept>

#include "sensors/scene_meshes.h"
#include "sensors/simulated_camera.h"
#include "world/robot_simulation.h"
#include "world/urdf_import.h"

namespace ipsim::robot {

namespace {

world::SimulatedRobot LoadRobot(const SimRobotDescription& robot) {
  world::SimulatedRobot simulated;
  world::ArticulatedObject& arm = simulated.arm;
  arm = world::ReadUrdf(robot.arm_urdf);
  arm.X_WR = robot.X_WA;
  const std::vector<int> movable = arm.MovableJoints();
  if (robot.q0.size() != static_cast<Eigen::Index>(movable.size()))
    throw std::invalid_argument("robot.q0: needs " + std::to_string(movable.size()) +
                                " joint angles");
  for (size_t k = 0; k < movable.size(); ++k) arm.joints[movable[k]].q0 = robot.q0[k];
  // The arm and its flange are checked where they are simulated (world::RobotSimulation, and
  // world::ArmMassMatrix before it).
  simulated.flange_link = robot.flange_link;
  simulated.hand = robot.hand;
  simulated.X_FH = robot.X_FH;
  simulated.pressure_time_constant = robot.pressure_time_constant;
  simulated.gains = robot.gains;
  if (simulated.gains.stiffness.size() == 0)
    simulated.gains = world::DefaultArmGains(world::ArmMassMatrix(simulated), 30.0, 0.002);
  return simulated;
}

}  // namespace

world::JointImpedanceGains ArmGains(const SimRobotDescription& robot) {
  return LoadRobot(robot).gains;
}

struct SimBackend::Impl {
  Impl(const world::ArticulatedObject& object, const SimRobotDescription& description,
       const world::SimulationSettings& settings, const std::optional<SimCamera>& camera)
      : robot(description),
        camera_description(camera),
        sim(object, LoadRobot(description), settings) {}

  SimRobotDescription robot;
  std::optional<SimCamera> camera_description;
  world::RobotSimulation sim;

  // The camera over the object's, the arm's and the hand's meshes (mutable: rendering a frame
  // changes nothing in the simulated world).
  mutable std::unique_ptr<sensors::SimulatedCamera> camera;
  sensors::ObjectRenderScene object_scene;
  sensors::ObjectRenderScene arm_scene;
  std::vector<common::Pose> X_BM_hand;  // Each hand body's mesh (palm, segments) in the body.

  // The wrist sensor's model, if any, and its latest readings: a tare averages the last
  // kTareReadings, taken at rest, not everything since the previous tare (which would include
  // the loads of a whole interaction).
  static constexpr size_t kTareReadings = 20;
  mutable std::unique_ptr<sensors::ForceTorqueSensor> ft_sensor;
  mutable std::deque<sensors::ForceTorqueReading> ft_recent;

  // The encoders, if modelled: mutable because a reading samples and holds, as the sensor does,
  // while asking for the arm state changes nothing in the simulated world.
  mutable std::unique_ptr<sensors::JointEncoders> encoders;

  void SetUpCamera(const world::ArticulatedObject& scene_object) {
    const SimCamera& description = *camera_description;
    object_scene = sensors::MakeObjectRenderScene(scene_object);
    sensors::Appearance metal;
    metal.texture = sensors::RenderMesh::kNone;
    metal.color = Eigen::Vector3f(0.75f, 0.75f, 0.78f);
    const world::ArticulatedObject& arm = sim.arm();
    arm_scene = sensors::MakeObjectRenderScene(
        arm, std::vector<sensors::Appearance>(arm.links.size(), metal));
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
    const Eigen::Matrix3d R_BS =
        Eigen::AngleAxisd(-M_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();  // z -> y
    const int num_segments = static_cast<int>(sim.HandBodyPoses().size()) - 1;
    for (int i = 0; i < num_segments; ++i) {
      const bool thumb = i >= h.fingers * h.segments;
      meshes.push_back(sensors::CylinderMesh(h.segment_radius, h.segment_length, 12, silicone));
      X_BM_hand.push_back(common::Pose{
          R_BS, Eigen::Vector3d(0.0, (thumb ? -1.0 : 1.0) * h.segment_length / 2.0, 0.0)});
    }
    camera = std::make_unique<sensors::SimulatedCamera>(
        common::CameraCalibration{description.intrinsics, description.X_WC}, std::move(meshes),
        description.noise, description.room);
  }
};

SimBackend::SimBackend(const world::ArticulatedObject& object, const SimRobotDescription& robot,
                       const world::SimulationSettings& settings,
                       const std::optional<SimCamera>& camera)
    : impl_(std::make_unique<Impl>(object, robot, settings, camera)) {
  Impl& s = *impl_;
  if (s.camera_description) s.SetUpCamera(object);
  if (s.robot.ft_sensor)
    s.ft_sensor = std::make_unique<sensors::ForceTorqueSensor>(*s.robot.ft_sensor);
  if (s.robot.encoders) {
    if (s.robot.encoders->counts_per_revolution.size() != static_cast<size_t>(s.robot.q0.size()))
      throw std::invalid_argument(
          "robot.encoders: " + std::to_string(s.robot.encoders->counts_per_revolution.size()) +
          " resolutions for " + std::to_string(s.robot.q0.size()) + " arm joints");
    s.encoders = std::make_unique<sensors::JointEncoders>(*s.robot.encoders);
  }
}

SimBackend::~SimBackend() = default;

int SimBackend::num_arm_joints() const { return impl_->sim.num_arm_joints(); }

double SimBackend::Now() const { return impl_->sim.Now(); }

void SimBackend::AdvanceTo(double time) {
  if (std::string failure = impl_->sim.AdvanceTo(time); !failure.empty())
    throw BackendError(failure);
}

common::ArmState SimBackend::GetArmState() const {
  const world::RobotSimulation& sim = impl_->sim;
  common::ArmState arm;
  arm.time = sim.Now();
  arm.q = sim.ArmPositions();
  arm.qdot = sim.ArmVelocities();
  arm.torque = sim.ArmTorques();
  if (impl_->encoders) {
    const sensors::JointEncoderReading reading = impl_->encoders->Read(arm.q, arm.time);
    arm.q = reading.position;
    arm.qdot = reading.velocity;
  }
  return arm;
}

void SimBackend::CommandArm(const common::ArmCommand& command) {
  impl_->sim.SetArmTarget(command.q_desired, command.qdot_desired);
}

void SimBackend::CommandHand(double pressure) { impl_->sim.SetHandPressure(pressure); }

common::Wrench SimBackend::GetWristWrench() const {
  const Impl& s = *impl_;
  common::Wrench wrench = s.sim.WristWrench();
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
  std::vector<common::Pose> X_WM = s.object_scene.MeshPoses(s.sim.ObjectLinkPoses());
  const std::vector<common::Pose> arm_poses = s.arm_scene.MeshPoses(s.sim.ArmLinkPoses());
  X_WM.insert(X_WM.end(), arm_poses.begin(), arm_poses.end());
  const std::vector<common::Pose> X_WB_hand = s.sim.HandBodyPoses();
  for (size_t i = 0; i < X_WB_hand.size(); ++i) X_WM.push_back(X_WB_hand[i] * s.X_BM_hand[i]);
  return s.camera->Render(Now(), X_WM);
}

std::optional<common::CameraCalibration> SimBackend::GetCameraCalibration() const {
  const std::optional<SimCamera>& camera = impl_->camera_description;
  if (!camera) return std::nullopt;
  return common::CameraCalibration{camera->intrinsics, camera->X_WC};
}

double SimBackend::ObjectJointQ(int joint_index) const {
  return impl_->sim.ObjectJointQ(joint_index);
}

double SimBackend::ObjectJointQdot(int joint_index) const {
  return impl_->sim.ObjectJointQdot(joint_index);
}

std::vector<std::string> SimBackend::ObjectColumns() const { return impl_->sim.ObjectColumns(); }

void SimBackend::SampleObject(std::vector<double>* row) { impl_->sim.SampleObject(row); }

std::vector<world::JointOutcome> SimBackend::ObjectOutcomes() const {
  return impl_->sim.ObjectOutcomes();
}

common::Pose SimBackend::HandPose() const { return impl_->sim.HandPose(); }

double SimBackend::HandMass() const { return impl_->sim.HandMass(); }

const world::JointImpedanceGains& SimBackend::gains() const { return impl_->sim.gains(); }

long SimBackend::steps() const { return impl_->sim.steps(); }

long SimBackend::realizations() const { return impl_->sim.realizations(); }

}  // namespace ipsim::robot
