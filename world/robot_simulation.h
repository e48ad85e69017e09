#pragma once

/// @file
/// The simulated robot in its world: an arm under joint impedance control, the soft hand on its
/// flange, and an articulated object, in one Simbody system that is stepped on demand. Simbody
/// stays inside; callers see poses, joint vectors and wrenches.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/pose.h"
#include "common/robot_signals.h"
#include "world/articulated_object.h"
#include "world/joint_impedance_gains.h"
#include "world/simulation.h"
#include "world/soft_hand.h"

namespace ipsim::world {

/// What RobotSimulation assembles for the robot: its arm, hand and low-level control.
struct SimulatedRobot {
  /// The arm: its base pose is arm.X_WR, and each movable joint's q0 is its initial angle.
  ArticulatedObject arm;
  std::string flange_link;   ///< The arm link the hand is mounted on.
  SoftHandDescription hand;  ///< The soft hand on the flange.
  common::Pose X_FH;         ///< The hand frame H (= the wrist sensor's frame S) on the flange F.
  /// Time constant of the hand's pneumatic pressure response, seconds: the pressure approaches
  /// the commanded one exponentially; 0 follows the command at once.
  double pressure_time_constant = 0.1;
  /// The controller's gains, one entry per movable arm joint (see DefaultArmGains()).
  JointImpedanceGains gains;
};

/// The mass matrix of `robot`'s movable arm joints (rows and columns in their order) at q0 with
/// the hand mounted, kg m^2: what DefaultArmGains() chooses gains from. Throws
/// std::invalid_argument for an invalid arm, an arm without the flange link or an invalid hand.
Eigen::MatrixXd ArmMassMatrix(const SimulatedRobot& robot);

/// The arm, the hand and the object, simulated together.
///
/// The arm's movable joints follow a joint impedance controller with gravity compensation that
/// samples the state at every control tick (t = k * gains.period) and holds its torques until the
/// next, as the real WAM's 500 Hz loop does; a new target takes effect at the next tick. The hand
/// is welded to the flange through the wrist sensor and touches every link shape of the object.
class RobotSimulation {
 public:
  /// Assembles the world at rest: the object's joints at their q0, the arm at its q0 holding
  /// there, the hand relaxed. Throws std::invalid_argument for invalid settings (messages start
  /// with "simulation."), an invalid object, hand or gains.
  RobotSimulation(const ArticulatedObject& object, const SimulatedRobot& robot,
                  const SimulationSettings& settings);
  ~RobotSimulation();
  RobotSimulation(const RobotSimulation&) = delete;
  RobotSimulation& operator=(const RobotSimulation&) = delete;

  /// The simulated time, seconds.
  double Now() const;

  /// Integrates to `time` (>= Now(); a time within 1e-9 s of a control tick is that tick).
  /// Returns "" or why the simulation cannot go on ("simulation failed: ..." for an integrator
  /// error, "simulation diverged: ..." for a non-finite state, a kinetic-energy blow-up or a spent
  /// step budget). Throws std::invalid_argument for a time in the past.
  std::string AdvanceTo(double time);

  /// The number of controlled (movable) arm joints.
  int num_arm_joints() const;
  /// The arm's joint angles, rad (m for a prismatic joint), and speeds now.
  Eigen::VectorXd ArmPositions() const;
  Eigen::VectorXd ArmVelocities() const;
  /// The torques the controller holds since its last tick, N m.
  Eigen::VectorXd ArmTorques() const;
  /// Sets the controller's target; it takes effect at the next tick. Throws
  /// std::invalid_argument for a wrong size or a non-finite entry.
  void SetArmTarget(const Eigen::VectorXd& q_desired, const Eigen::VectorXd& qdot_desired);

  /// Commands the hand's actuation pressure, clamped to [0, 1]; the pressure follows with the
  /// robot's time constant. Throws std::invalid_argument for a non-finite pressure.
  void SetHandPressure(double pressure);

  /// The wrench the hand exerts on the wrist sensor now, in the sensor frame S, exact.
  common::Wrench WristWrench() const;

  /// World poses now of every link of the object and of the arm (in link order), and of the
  /// hand's bodies: the palm (frame H), then the finger segments root to tip, the thumb's last.
  std::vector<common::Pose> ObjectLinkPoses() const;
  std::vector<common::Pose> ArmLinkPoses() const;
  std::vector<common::Pose> HandBodyPoses() const;
  /// The hand frame H in the world now.
  common::Pose HandPose() const;
  /// The hand's mass (palm and finger segments), kg.
  double HandMass() const;

  /// Ground truth of the object's joint `joint_index` (into ArticulatedObject::joints) now.
  double ObjectJointQ(int joint_index) const;
  double ObjectJointQdot(int joint_index) const;
  /// The columns q_, qdot_, friction_ and mode_ of every movable object joint, as Simulate()
  /// writes them; SampleObject() appends their values now and updates the joints' outcomes.
  std::vector<std::string> ObjectColumns() const;
  void SampleObject(std::vector<double>* row);
  /// The object joints' outcomes over the samples so far, breakaway times and counts included.
  std::vector<JointOutcome> ObjectOutcomes() const;

  /// The arm as simulated (its q0 set) and the controller's gains.
  const ArticulatedObject& arm() const;
  const JointImpedanceGains& gains() const;
  /// Integrator steps and realizations so far.
  long steps() const;
  long realizations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::world
