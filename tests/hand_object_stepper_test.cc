// The selector's hand-object stepper on its own: exact stiction, kinetic sliding, the fixed
// steps, and what it refuses.

#include "world/hand_object_stepper.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "test_support.h"
#include "world/hand_object_simulation.h"
#include "world/soft_hand_physics.h"

namespace ipsim::world {
namespace {

constexpr double kG = 9.81;

/// A block of `mass` on a vertical slider with the given friction, far from the hand: gravity
/// is its only load.
ArticulatedObject HangingBlock(double mass, double stiction, double kinetic) {
  ArticulatedObject object;
  object.name = "hanging_block";
  Link rail;
  rail.name = "rail";
  Link block;
  block.name = "block";
  block.shapes.push_back(Shape{Box{Eigen::Vector3d(0.1, 0.1, 0.1)}, common::Pose{}});
  block.inertial.mass = mass;
  block.inertial.I_Lcm_L = Eigen::Matrix3d::Identity() * 1e-3;
  object.links = {rail, block};
  Joint slide;
  slide.name = "z";
  slide.type = common::JointType::kPrismatic;
  slide.parent = "rail";
  slide.child = "block";
  slide.axis_J = Eigen::Vector3d::UnitZ();
  slide.friction = {stiction, kinetic, 0.0};
  object.joints = {slide};
  return object;
}

/// The hand held still a metre away from the block.
HandCommand HandAside() {
  HandCommand command;
  command.times = {0.0};
  common::Pose X_WH;
  X_WH.p = Eigen::Vector3d(1.0, 0.0, 0.0);
  command.X_WH = {X_WH};
  command.pressure.times = {0.0};
  command.pressure.values = {0.0};
  return command;
}

const Eigen::Vector3d kGravity_W(0.0, 0.0, -kG);

TEST(HandObjectStepper, AJointLoadedBelowItsStictionDoesNotMoveAtAll) {
  // 1 kg on a joint that holds 10 N: the 9.81 N weight never breaks it loose, and held by
  // stiction the joint does not creep by a single bit.
  HandObjectStepper world(HangingBlock(1.0, 10.0, 5.0), SoftHandDescription{}, HandAside(),
                          kGravity_W, 1e-3);
  ASSERT_EQ(world.AdvanceTo(1.0), "");
  EXPECT_EQ(world.JointQ(0), 0.0);
  EXPECT_EQ(world.JointU(0), 0.0);
  EXPECT_TRUE(world.IsSticking(0));
  EXPECT_EQ(world.statistics().friction_transitions, 0);
}

TEST(HandObjectStepper, AJointLoadedAboveItsStictionSlidesAgainstItsKineticFriction) {
  // 1 kg on a joint that holds 9 N and slides against 4 N: it falls at g - 4 m/s^2 from the
  // first step on.
  HandObjectStepper world(HangingBlock(1.0, 9.0, 4.0), SoftHandDescription{}, HandAside(),
                          kGravity_W, 1e-3);
  ASSERT_EQ(world.AdvanceTo(0.5), "");
  const double a = kG - 4.0;
  EXPECT_FALSE(world.IsSticking(0));
  EXPECT_NEAR(world.JointU(0), -a * 0.5, 1e-9);
  // Implicit Euler lags the exact parabola by half a step's worth of speed.
  EXPECT_NEAR(world.JointQ(0), -0.5 * a * 0.25, a * 0.5 * 1e-3);
  EXPECT_EQ(world.statistics().friction_transitions, 1);
}

TEST(HandObjectStepper, EqualStepsEndExactlyOnTheRequestedTimes) {
  HandObjectStepper world(HangingBlock(1.0, 10.0, 5.0), SoftHandDescription{}, HandAside(),
                          kGravity_W, 1e-3);
  ASSERT_EQ(world.AdvanceTo(0.0105), "");
  EXPECT_EQ(world.time(), 0.0105);
  EXPECT_EQ(world.statistics().steps, 11);  // 11 steps of 0.95 ms, none above 1 ms.
  EXPECT_THROW(world.AdvanceTo(0.01), std::invalid_argument);
}

TEST(HandObjectStepper, AFreeHandFollowsItsCommandedPose) {
  // Without contact the palm settles on its wrist spring: offset by its weight over the
  // spring's stiffness, no more.
  HandObjectStepper world(HangingBlock(1.0, 10.0, 5.0), SoftHandDescription{}, HandAside(),
                          kGravity_W, 1e-3);
  ASSERT_EQ(world.AdvanceTo(1.0), "");
  const SoftHandDescription hand;
  const double weight = (hand.palm_mass + 4 * hand.segments * hand.segment_mass) * kG;
  EXPECT_NEAR(world.PalmPose().p.z(), -weight / hand.drive_stiffness, 2e-4);
  EXPECT_EQ(world.CountContacts(), 0);
}

TEST(HandObjectStepper, AnArmHeldHandCarriesItsOwnWeight) {
  // An arm's gravity compensation carries the hand: the palm stays on its command. The same
  // impedance as the hand's own spring, so only the weight's support differs from the test above.
  HandCommand command = HandAside();
  command.wrist = {IsotropicWristImpedance(SoftHandDescription{})};
  HandObjectStepper world(HangingBlock(1.0, 10.0, 5.0), SoftHandDescription{}, command, kGravity_W,
                          1e-3);
  ASSERT_EQ(world.AdvanceTo(1.0), "");
  EXPECT_NEAR(world.PalmPose().p.z(), 0.0, 1e-5);
  EXPECT_NEAR(world.PalmPose().p.x(), 1.0, 1e-5);
}

TEST(HandObjectSimulation, AnArmHeldHandCarriesItsOwnWeightInSimbodyToo) {
  HandCommand command = HandAside();
  command.times = {0.0, 0.5};
  command.X_WH.push_back(command.X_WH.front());
  SimulationSettings settings;
  settings.duration = 0.5;
  settings.integrator.type = IntegratorType::kCpodes;
  settings.integrator.accuracy = 1e-6;
  const auto final_palm_z = [&](const HandCommand& run) {
    const HandSimulationResult result =
        SimulateHandOnObject(HangingBlock(1.0, 10.0, 5.0), SoftHandDescription{}, run, settings);
    const auto column = std::find(result.series.columns.begin(), result.series.columns.end(),
                                  std::string("palm_z"));
    return result.series.rows.back()[column - result.series.columns.begin()];
  };
  EXPECT_LT(final_palm_z(command), -1e-3);  // On the hand's own spring it sags.
  command.wrist.assign(2, IsotropicWristImpedance(SoftHandDescription{}));
  EXPECT_NEAR(final_palm_z(command), 0.0, 1e-5);
}

TEST(WristWrench, IsTheImpedanceTimesTheRotationThenPositionError) {
  WristImpedance wrist;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) wrist.stiffness(i, j) = (i == j ? 10.0 : 0.0) + 0.1 * (i + j);
  wrist.damping = 0.5 * wrist.stiffness;
  common::Pose X_WT, X_WP;
  X_WT.R = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WT.p = Eigen::Vector3d(0.01, -0.02, 0.03);
  Eigen::Vector3d torque, force;
  WristWrench(wrist, X_WT, Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::Zero(), X_WP,
              Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0.0, 0.0), &torque, &force);
  Eigen::Matrix<double, 6, 1> e, de, expected;
  e << 0.0, 0.0, 0.1, 0.01, -0.02, 0.03;
  de << 0.0, 0.0, 1.0, -0.2, 0.0, 0.0;
  expected = wrist.stiffness * e + wrist.damping * de;
  EXPECT_LT((torque - expected.head<3>()).norm(), 1e-12);
  EXPECT_LT((force - expected.tail<3>()).norm(), 1e-12);
}

TEST(HandObjectStepper, RejectsANonPositiveTimeStepAndABadCommand) {
  EXPECT_THROW(HandObjectStepper(HangingBlock(1.0, 1.0, 1.0), SoftHandDescription{}, HandAside(),
                                 kGravity_W, 0.0),
               std::invalid_argument);
  HandCommand empty;
  EXPECT_THROW(HandObjectStepper(HangingBlock(1.0, 1.0, 1.0), SoftHandDescription{}, empty,
                                 kGravity_W, 1e-3),
               std::invalid_argument);
  HandCommand two_wrists = HandAside();
  two_wrists.wrist.assign(2, WristImpedance{});
  EXPECT_THROW(HandObjectStepper(HangingBlock(1.0, 1.0, 1.0), SoftHandDescription{}, two_wrists,
                                 kGravity_W, 1e-3),
               std::invalid_argument);
  HandCommand nan_wrist = HandAside();
  nan_wrist.wrist.assign(1, WristImpedance{});
  nan_wrist.wrist[0].stiffness(2, 2) = std::nan("");
  EXPECT_THROW(HandObjectStepper(HangingBlock(1.0, 1.0, 1.0), SoftHandDescription{}, nan_wrist,
                                 kGravity_W, 1e-3),
               std::invalid_argument);
}

TEST(HandObjectStepper, ASimulationThatIsNotAnActionRefusesTheStepperByName) {
  SimulationSettings settings;
  settings.integrator.type = IntegratorType::kImplicitEuler;
  try {
    SimulateHandOnObject(HangingBlock(1.0, 10.0, 5.0), SoftHandDescription{}, HandAside(),
                         settings);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("implicit-euler"), std::string::npos) << e.what();
  }
}

TEST(HandObjectStepper, ASpentStepBudgetIsADivergedAction) {
  SimulationSettings settings;
  settings.duration = 0.2;
  settings.report_interval = 0.05;
  settings.integrator.type = IntegratorType::kImplicitEuler;
  settings.integrator.max_step = 1e-3;
  settings.integrator.max_steps = 100;
  ActionRollout rollout;
  rollout.command = HandAside();
  rollout.closed_time = 0.2;  // Nothing decided before the end.
  rollout.goal_joint = 0;
  rollout.q_goal = 0.1;
  const ActionOutcome outcome =
      SimulateAction(HangingBlock(1.0, 10.0, 5.0), SoftHandDescription{}, rollout, settings);
  EXPECT_EQ(outcome.status, ActionStatus::kDiverged);
  EXPECT_NE(outcome.message.find("step budget"), std::string::npos) << outcome.message;
}

/// A fixed wall, 20 cm thick, whose face is the plane x = 0.05: a box, or the same box as a
/// triangle mesh written to `mesh_dir`.
ArticulatedObject Wall(const std::string& mesh_dir) {
  ArticulatedObject object;
  object.name = "wall";
  Link wall;
  wall.name = "wall";
  const common::Pose X_LG{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.15, 0.0, 0.0)};
  if (mesh_dir.empty()) {
    wall.shapes.push_back(Shape{Box{Eigen::Vector3d(0.2, 1.0, 1.0)}, X_LG});
  } else {
    const std::string file = mesh_dir + "/wall.obj";
    std::ofstream obj(file);
    for (int i = 0; i < 8; ++i)
      obj << "v " << (i & 1 ? 0.1 : -0.1) << " " << (i & 2 ? 0.5 : -0.5) << " "
          << (i & 4 ? 0.5 : -0.5) << "\n";
    // Counter-clockwise seen from outside.
    for (const char* face : {"1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"})
      obj << "f " << face << "\n";
    obj.close();
    Mesh mesh;
    mesh.file = file;
    wall.shapes.push_back(Shape{mesh, X_LG});
  }
  object.links = {wall};
  return object;
}

/// The palm turned with its back (-z_H) towards the wall and driven 4 cm into it: its final
/// distance from the wall's face (negative inside), metres.
double PalmBackAgainstTheWall(const ArticulatedObject& wall) {
  HandCommand command;
  common::Pose X_WH;
  X_WH.R.col(2) = -Eigen::Vector3d::UnitX();
  X_WH.R.col(0) = Eigen::Vector3d::UnitZ();
  X_WH.R.col(1) = X_WH.R.col(2).cross(X_WH.R.col(0));
  common::Pose into = X_WH;
  into.p.x() = 0.06;  // The back face would lie at x = 0.09, 4 cm deep.
  command.times = {0.0, 0.3};
  command.X_WH = {X_WH, into};
  command.pressure.times = {0.0};
  command.pressure.values = {0.0};
  HandObjectStepper world(wall, SoftHandDescription{}, command, Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_EQ(world.AdvanceTo(0.6), "");
  EXPECT_GT(world.CountContacts(), 0);
  const double back_x = world.PalmPose().p.x() + SoftHandDescription{}.palm_size.z();
  return 0.05 - back_x;
}

TEST(HandObjectStepper, ThePalmsBackDoesNotPassThroughABox) {
  // 80 N of wrist spring pushes the back into the wall; the rounded palm holds it within a few
  // millimetres (spheres at the contact face's corners alone, reaching 2 cm of the palm's 3 cm
  // thickness, let the back sink over a centimetre in).
  const double gap = PalmBackAgainstTheWall(Wall(""));
  std::cout << "palm back against a box: " << gap * 1000.0 << " mm\n";
  EXPECT_GT(gap, -0.005) << gap;
}

TEST(HandObjectStepper, ThePalmsBackDoesNotPassThroughAMesh) {
  const double gap =
      PalmBackAgainstTheWall(Wall(ipsim::testing::ScratchDir("palm_wall_mesh").string()));
  std::cout << "palm back against a mesh: " << gap * 1000.0 << " mm\n";
  EXPECT_GT(gap, -0.005) << gap;
}

}  // namespace
}  // namespace ipsim::world
