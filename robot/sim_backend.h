#pragma once

/// @file
/// The simulated robot behind the Backend interface: the WAM with joint impedance control, the
/// soft hand on its wrist through the F/T sensor, and the articulated object, simulated by
/// world::RobotSimulation and seen by the simulated sensors.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/camera.h"
#include "common/name_value.h"
#include "common/rgbd_frame.h"
#include "robot/backend.h"
#include "sensors/depth_noise.h"
#include "sensors/force_torque_sensor.h"
#include "sensors/joint_encoders.h"
#include "sensors/room.h"
#include "world/articulated_object.h"
#include "world/joint_impedance_gains.h"
#include "world/simulation.h"
#include "world/soft_hand.h"

namespace ipsim::robot {

/// A static RGB-D camera in the simulated world.
struct SimCamera {
  common::Pose X_WC;  ///< Camera frame C (x right, y down, z forward) in the world.
  common::CameraIntrinsics intrinsics;
  sensors::DepthNoiseOptions noise;  ///< Structured-light depth noise; `enabled = false` for none.
  /// The room around the scene (floor and walls) the camera sees; none if absent.
  std::optional<sensors::RoomDescription> room = sensors::RoomDescription{};

  /// Declares every field once, for the scenario reader and writer and the docs. The noise's
  /// seed is not a field: scenarios derive it from their own.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("pose", &X_WC)
                 .Required()
                 .Doc("X_WC; the camera frame has x right, y down, z forward."));
    a->Visit(Field("intrinsics", &intrinsics).Doc("Pinhole intrinsics and clip range."));
    a->Visit(Field("noise", &noise)
                 .Doc("Structured-light depth noise (sensors/depth_noise.h); `{enabled: false}` "
                      "for none."));
    a->Visit(Field("room", &room)
                 .Doc("A textured floor and three walls around the scene (sensors/room.h), so that "
                      "the static "
                      "environment shows features beyond the object; null for none."));
  }
};

/// What the simulated robot is made of.
struct SimRobotDescription {
  std::string arm_urdf;                   ///< The WAM (scenarios/robots/wam7.urdf).
  std::string flange_link = "wam_link7";  ///< The link the hand is mounted on.
  common::Pose X_WA;                      ///< The arm's base in the world.
  Eigen::VectorXd q0;                     ///< Initial joint angles (size 7), rad.
  /// Joint impedance gains; empty vectors choose gains from the arm's inertia at q0: each joint
  /// critically damped at 30 rad/s within the 500 Hz hold's stability (world::DefaultArmGains()).
  world::JointImpedanceGains gains;
  world::SoftHandDescription hand;
  /// The hand frame H (= sensor frame S) relative to the flange frame F.
  common::Pose X_FH;
  /// Time constant of the hand's pneumatic pressure response, seconds: the pressure approaches
  /// the commanded one exponentially (the RBO Hand 2's valves and tubing take a few tenths of a
  /// second to inflate it).
  double pressure_time_constant = 0.1;
  /// The wrist sensor's model (ATI Gamma: bias, noise, quantization, saturation, sample rate);
  /// absent, GetWristWrench() returns the ideal wrench.
  std::optional<sensors::ForceTorqueSensorOptions> ft_sensor;
  /// The arm's joint encoders (the WAM's counts per revolution, sampled at 500 Hz); absent,
  /// GetArmState() returns the exact joint angles and speeds. Present, it returns the encoder
  /// reading: angles on the count grid and speeds as finite differences of consecutive samples
  /// (zero on the first sample), as the WAM's own controller sees them. Control itself stays on
  /// the exact state, since the simulated impedance loop stands for the robot's own 500 Hz loop.
  std::optional<sensors::JointEncoderOptions> encoders;

  /// Declares the fields a scenario's `world.robot` sets, once. Not fields: `gains` (always
  /// chosen from the arm's inertia) and the F/T
  /// sensor's seed (the scenario's).
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(
        Field("arm_urdf", &arm_urdf).Required().Path().Doc("The arm, e.g. `robots/wam7.urdf`."));
    a->Visit(Field("flange_link", &flange_link).Doc("The link the hand is mounted on."));
    a->Visit(Field("base_pose", &X_WA).Doc("X_WA, the arm's base in the world."));
    a->Visit(
        Field("q0", &q0).Unit("rad").Required().Doc("Initial joint angles, one per arm joint."));
    a->Visit(
        Field("hand_mount", &X_FH).Doc("X_FH: the hand frame (= F/T sensor frame) on the flange."));
    a->Visit(Field("hand", &hand).Doc("The soft hand (world/soft_hand.h)."));
    a->Visit(Field("pressure_time_constant", &pressure_time_constant)
                 .Unit("s")
                 .NonNegative()
                 .Doc("First-order response of the hand's pneumatic pressure."));
    a->Visit(Field("ft_sensor", &ft_sensor)
                 .Doc("The wrist wrench through the ATI Gamma model "
                      "(sensors/force_torque_sensor.h), seeded "
                      "from `seed`; null gives the ideal wrench."));
    a->Visit(Field("encoders", &encoders)
                 .Doc("The arm's joint state through encoders (sensors/joint_encoders.h): angles "
                      "on the count "
                      "grid, speeds as finite differences; null gives the exact state. Control "
                      "runs on the "
                      "exact state either way, but planning and the recorded `arm_q_*` use the "
                      "reading."));
  }
};

/// The joint impedance gains SimBackend runs `robot`'s arm with: its own, or when it gives none,
/// world::DefaultArmGains from the arm's inertia at q0. Throws std::invalid_argument as SimBackend
/// does for an arm that cannot be loaded.
world::JointImpedanceGains ArmGains(const SimRobotDescription& robot);

/// A Backend over world::RobotSimulation, with the simulated camera, wrist sensor and encoders
/// of sensors/. The estimator and selector see only the Backend interface;
/// the ground-truth accessors below are for outputs and tests.
class SimBackend : public Backend {
 public:
  /// Builds the world, with `camera` (if any) watching the object, the arm and the hand. Throws
  /// std::invalid_argument for an invalid object, robot or settings, or std::runtime_error for a
  /// missing URDF.
  SimBackend(const world::ArticulatedObject& object, const SimRobotDescription& robot,
             const world::SimulationSettings& settings,
             const std::optional<SimCamera>& camera = std::nullopt);
  ~SimBackend() override;

  int num_arm_joints() const override;
  double Now() const override;
  void AdvanceTo(double time) override;
  common::ArmState GetArmState() const override;
  void CommandArm(const common::ArmCommand& command) override;
  void CommandHand(double pressure) override;
  common::Wrench GetWristWrench() const override;
  void TareWristSensor() override;
  /// Renders the scene now (object, arm and hand) if there is a camera; the depth noise of
  /// frame k is drawn from its own stream, so frames are reproducible.
  std::optional<common::RgbdFrame> GetRgbdFrame() const override;
  /// The camera's intrinsics and pose as given (a simulated camera is
  /// perfectly calibrated); none without a camera.
  std::optional<common::CameraCalibration> GetCameraCalibration() const override;

  /// Ground truth: the object's joint `joint_index` configuration now.
  double ObjectJointQ(int joint_index) const;
  /// Ground truth: the object's joint `joint_index` speed now.
  double ObjectJointQdot(int joint_index) const;
  /// Ground truth for outputs: the columns q_, qdot_, friction_, mode_ of every movable object
  /// joint (as world::Simulate writes them), their values now, and the joints' outcomes over the
  /// samples taken so far (breakaway times and counts included).
  std::vector<std::string> ObjectColumns() const;
  void SampleObject(std::vector<double>* row);
  std::vector<world::JointOutcome> ObjectOutcomes() const;
  /// Ground truth: the hand frame in the world now.
  common::Pose HandPose() const;
  /// Ground truth: the hand's mass (palm and fingers), kg.
  double HandMass() const;
  /// The gains in use.
  const world::JointImpedanceGains& gains() const;
  /// Integrator steps and realizations so far.
  long steps() const;
  long realizations() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::robot
