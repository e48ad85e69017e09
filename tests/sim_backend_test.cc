// The simulated robot behind the Backend interface: WAM, impedance control, hand and F/T sensor.

#include <gtest/gtest.h>

#include <cmath>

#include "app/scenario.h"
#include "robot/action.h"
#include "robot/action_executor.h"
#include "robot/sim_backend.h"
#include "sensors/force_torque_sensor.h"
#include "test_support.h"
#include "world/urdf_import.h"

namespace ipsim::robot {
namespace {

SimRobotDescription Wam() {
  SimRobotDescription robot;
  robot.arm_urdf = std::string(IPSIM_SOURCE_ROOT) + "/scenarios/robots/wam7.urdf";
  robot.X_WA.p = Eigen::Vector3d(0.1, -0.2, 0.4);  // Beside the cabinet's axis, below the handle.
  robot.q0.resize(7);
  robot.q0 << 0.0, 0.6, 0.0, 1.6, 0.0, -0.6, 0.0;
  robot.X_FH.p = Eigen::Vector3d(0.0, 0.0, 0.063);  // Sensor (33 mm) plus the palm (30 mm).
  return robot;
}

world::SimulationSettings RobotSettings() {
  world::SimulationSettings settings;
  settings.integrator.type = world::IntegratorType::kRungeKuttaMerson;
  settings.integrator.accuracy = 1e-3;
  settings.integrator.max_step = 0.002;
  return settings;
}

world::ArticulatedObject Drawer() {
  return app::LoadScenario(ipsim::testing::ScenarioDir() + "/drawer.yaml").object;
}

TEST(SimBackend, StaticHandReadsItsOwnWeight) {
  SimBackend backend(Drawer(), Wam(), RobotSettings());
  EXPECT_EQ(backend.num_arm_joints(), 7);
  backend.AdvanceTo(1.5);
  const common::Wrench wrench = backend.GetWristWrench();
  const common::Pose X_WH = backend.HandPose();
  const Eigen::Vector3d weight_S =
      X_WH.R.transpose() * (backend.HandMass() * Eigen::Vector3d(0, 0, -9.81));
  EXPECT_NEAR((wrench.force_S - weight_S).norm() / weight_S.norm(), 0.0, 1e-3)
      << wrench.force_S.transpose() << " vs " << weight_S.transpose();
  // The arm holds its pose: gravity compensation covers the hand too.
  const common::ArmState arm = backend.GetArmState();
  EXPECT_LT((arm.q - Wam().q0).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_NEAR(arm.time, 1.5, 1e-12);
}

TEST(SimBackend, ModelledWristSensorHasABiasThatTaringRemoves) {
  SimRobotDescription robot = Wam();
  robot.ft_sensor = sensors::ForceTorqueSensorOptions{};
  robot.ft_sensor->seed = 7;
  SimBackend backend(Drawer(), robot, RobotSettings());
  backend.AdvanceTo(1.5);
  const common::Pose X_WH = backend.HandPose();
  const Eigen::Vector3d weight_S =
      X_WH.R.transpose() * (backend.HandMass() * Eigen::Vector3d(0, 0, -9.81));
  // Before taring, the reading is off by the gauges' bias (about 1 N per axis).
  const common::Wrench raw = backend.GetWristWrench();
  EXPECT_GT((raw.force_S - weight_S).norm(), 0.2);
  // On the count grid: force in 1/40 N.
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(raw.force_S[i] * 40.0, std::round(raw.force_S[i] * 40.0), 1e-9);
  // Tared at rest, later readings are near zero: the weight went into the tare too.
  for (int k = 1; k <= 20; ++k) {
    backend.AdvanceTo(1.5 + 0.002 * k);
    backend.GetWristWrench();
  }
  backend.TareWristSensor();
  backend.AdvanceTo(1.6);
  EXPECT_LT(backend.GetWristWrench().force_S.norm(), 0.3);
}

TEST(SimBackend, ArmFollowsACommand) {
  SimBackend backend(Drawer(), Wam(), RobotSettings());
  common::ArmCommand command;
  command.q_desired = Wam().q0;
  command.q_desired[0] += 0.2;
  command.qdot_desired = Eigen::VectorXd::Zero(7);
  backend.CommandArm(command);
  backend.AdvanceTo(2.0);
  EXPECT_NEAR(backend.GetArmState().q[0], Wam().q0[0] + 0.2, 5e-3);
}

// The arm moving under a command, read every `period` from 0.1 s to 0.3 s by `backend`.
std::vector<common::ArmState> MovingArmStates(SimBackend& backend, double period) {
  common::ArmCommand command;
  command.q_desired = Wam().q0;
  command.q_desired[0] += 0.2;
  command.q_desired[3] -= 0.1;
  command.qdot_desired = Eigen::VectorXd::Zero(7);
  backend.CommandArm(command);
  std::vector<common::ArmState> states;
  for (int k = 0; k <= static_cast<int>(std::round(0.2 / period)); ++k) {
    backend.AdvanceTo(0.1 + period * k);
    states.push_back(backend.GetArmState());
  }
  return states;
}

TEST(SimBackend, EncodersPutTheArmStateOnTheCountGrid) {
  SimRobotDescription robot = Wam();
  robot.encoders = sensors::JointEncoderOptions{};
  const std::vector<double> cpr = robot.encoders->counts_per_revolution;
  SimBackend exact_backend(Drawer(), Wam(), RobotSettings());
  SimBackend encoded_backend(Drawer(), robot, RobotSettings());
  const double period = 0.02;  // Ten encoder samples.
  const std::vector<common::ArmState> exact = MovingArmStates(exact_backend, period);
  const std::vector<common::ArmState> encoded = MovingArmStates(encoded_backend, period);
  ASSERT_EQ(exact.size(), encoded.size());
  double largest_off_grid = 0.0;
  for (size_t k = 0; k < exact.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k));
    EXPECT_EQ(encoded[k].time, exact[k].time);
    for (int i = 0; i < 7; ++i) {
      const double step = 2.0 * M_PI / cpr[i];
      // The encoders change what the arm reports, not what it does: the same motion.
      const double counts = encoded[k].q[i] / step;
      EXPECT_NEAR(counts, std::round(counts), 1e-6) << "joint " << i;
      EXPECT_LE(std::abs(encoded[k].q[i] - exact[k].q[i]), 0.5 * step + 1e-12) << "joint " << i;
      const double exact_counts = exact[k].q[i] / step;
      largest_off_grid =
          std::max(largest_off_grid, std::abs(exact_counts - std::round(exact_counts)));
      // Speeds are differences of counts over the 0.02 s between readings, not the exact speed.
      if (k > 0) {
        EXPECT_NEAR(encoded[k].qdot[i], (encoded[k].q[i] - encoded[k - 1].q[i]) / period, 1e-9)
            << "joint " << i;
      }
    }
    EXPECT_EQ(encoded[k].torque, exact[k].torque);
  }
  // Without the model the angles are the exact ones, off the grid by up to half a count.
  EXPECT_GT(largest_off_grid, 0.1);
  // A speed is the mean speed over the period, off by at most one count per period (half a count
  // at each end).
  for (size_t k = 1; k < exact.size(); ++k) {
    for (int i = 0; i < 7; ++i) {
      const double mean_speed = (exact[k].q[i] - exact[k - 1].q[i]) / period;
      EXPECT_LE(std::abs(encoded[k].qdot[i] - mean_speed), 2.0 * M_PI / cpr[i] / period + 1e-9);
    }
  }
  EXPECT_EQ(encoded.front().qdot, Eigen::VectorXd::Zero(7));  // No previous sample yet.
}

TEST(SimBackend, EncodedArmStateIsDeterministic) {
  SimRobotDescription robot = Wam();
  robot.encoders = sensors::JointEncoderOptions{};
  SimBackend a(Drawer(), robot, RobotSettings());
  SimBackend b(Drawer(), robot, RobotSettings());
  const std::vector<common::ArmState> first = MovingArmStates(a, 0.01);
  const std::vector<common::ArmState> second = MovingArmStates(b, 0.01);
  ASSERT_EQ(first.size(), second.size());
  for (size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(first[k].q, second[k].q);
    EXPECT_EQ(first[k].qdot, second[k].qdot);
  }
}

TEST(SimBackend, EncodersNeedOneResolutionPerJoint) {
  SimRobotDescription robot = Wam();
  robot.encoders = sensors::JointEncoderOptions{};
  robot.encoders->counts_per_revolution.pop_back();
  EXPECT_THROW(SimBackend(Drawer(), robot, RobotSettings()), std::invalid_argument);
}

TEST(SimBackend, CameraSeesTheCabinetAndTheHand) {
  SimRobotDescription robot = Wam();
  SimCamera camera;
  // 1.6 m in front of the cabinet's face (x = 1.0), looking along +x, at the drawer's height.
  camera.X_WC.R.col(0) = -Eigen::Vector3d::UnitY();
  camera.X_WC.R.col(1) = -Eigen::Vector3d::UnitZ();
  camera.X_WC.R.col(2) = Eigen::Vector3d::UnitX();
  camera.X_WC.p = Eigen::Vector3d(-0.6, 0.0, 0.675);
  camera.noise.enabled = false;
  SimBackend backend(Drawer(), robot, RobotSettings(), camera);
  const std::optional<common::RgbdFrame> frame = backend.GetRgbdFrame();
  ASSERT_TRUE(frame.has_value());
  ASSERT_EQ(frame->width, 640);
  ASSERT_EQ(frame->depth_m.size(), 640u * 480u);
  // The image centre sees the bar handle's front (x = 0.93); 20 rows lower (6.6 cm below the
  // bar) the drawer's front (x = 0.98).
  EXPECT_NEAR(frame->depth_m[240 * 640 + 320], 0.93 + 0.6, 1e-3);
  EXPECT_NEAR(frame->depth_m[260 * 640 + 320], 0.98 + 0.6, 1e-3);
  // Something nearer than the cabinet is in view too: the arm or the hand.
  int nearer = 0;
  for (float d : frame->depth_m) nearer += std::isfinite(d) && d < 1.4f;
  EXPECT_GT(nearer, 100);
  // Without a camera there are no frames.
  SimBackend blind(Drawer(), Wam(), RobotSettings());
  EXPECT_FALSE(blind.GetRgbdFrame().has_value());
}

TEST(SimBackend, TimeOnlyRunsForwards) {
  SimBackend backend(Drawer(), Wam(), RobotSettings());
  backend.AdvanceTo(0.1);
  EXPECT_THROW(backend.AdvanceTo(0.05), std::invalid_argument);
}

ArmKinematics WamKinematics() {
  return ArmKinematics(world::ReadUrdf(Wam().arm_urdf), "wam_base", "wam_link7");
}

TEST(ExecuteAction, HandleGraspOpensTheDrawerWithTheWholeRobot) {
  const world::ArticulatedObject drawer = Drawer();
  SimBackend backend(drawer, Wam(), RobotSettings());
  const Action action = HookGrasp(Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitX(), 0.01);
  const world::HandCommand plan =
      PlanAction(action, GroundTruthJointModel(drawer, 0), ActionTiming{});
  std::vector<double> drawer_q;
  const ExecutionResult result =
      ExecuteAction(backend, WamKinematics(), Wam().X_WA, Wam().X_FH, plan, ExecutionOptions{},
                    [&](double) { drawer_q.push_back(backend.ObjectJointQ(0)); });
  ASSERT_EQ(result.status, ExecutionResult::Status::kOk) << result.message;
  EXPECT_GE(backend.ObjectJointQ(0), 0.2);
  ASSERT_EQ(drawer_q.size(), result.series.rows.size());
  // The wrist sensor felt the drawer's resistance while pulling it (kinetic friction 1 N along
  // the approach axis, z of the sensor frame).
  const int fz = result.series.FindColumn("ft_fz");
  double largest_pull = 0.0;
  for (const auto& row : result.series.rows) largest_pull = std::max(largest_pull, -row[fz]);
  EXPECT_GT(largest_pull, 0.5);
}

TEST(ExecuteAction, UnstableControlIsRecordedAsFailedNotACrash) {
  // Gains far beyond what a 500 Hz zero-order hold can stabilize on the wrist's small inertia.
  SimRobotDescription robot = Wam();
  robot.gains.stiffness = Eigen::VectorXd::Constant(7, 5e4);
  robot.gains.damping = Eigen::VectorXd::Constant(7, 500.0);
  robot.gains.torque_limit = Eigen::VectorXd::Constant(7, 1e6);
  const world::ArticulatedObject drawer = Drawer();
  SimBackend backend(drawer, robot, RobotSettings());
  const Action action = HookGrasp(Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitX(), 0.01);
  const world::HandCommand plan =
      PlanAction(action, GroundTruthJointModel(drawer, 0), ActionTiming{});
  const ExecutionResult result =
      ExecuteAction(backend, WamKinematics(), robot.X_WA, robot.X_FH, plan, ExecutionOptions{});
  EXPECT_EQ(result.status, ExecutionResult::Status::kFailed);
  EXPECT_NE(result.message.find("diverged"), std::string::npos) << result.message;
  EXPECT_FALSE(result.series.rows.empty());  // What happened before is kept.
}

TEST(ExecuteAction, UnreachableActionIsInfeasibleAndDoesNotMove) {
  const world::ArticulatedObject drawer = Drawer();
  SimBackend backend(drawer, Wam(), RobotSettings());
  // A handle 2.5 m away.
  const Action action = HookGrasp(Eigen::Vector3d(2.7, 0.0, 0.675), Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitX(), 0.01);
  const world::HandCommand plan =
      PlanAction(action, GroundTruthJointModel(drawer, 0), ActionTiming{});
  const ExecutionResult result =
      ExecuteAction(backend, WamKinematics(), Wam().X_WA, Wam().X_FH, plan, ExecutionOptions{});
  EXPECT_EQ(result.status, ExecutionResult::Status::kInfeasible);
  EXPECT_NE(result.message.find("unreachable"), std::string::npos) << result.message;
  EXPECT_EQ(backend.Now(), 0.0);
}

}  // namespace
}  // namespace ipsim::robot
