// The robot's self-filter: the arm's pixels, found from its measured joint angles alone.

#include <gtest/gtest.h>

#include <cmath>

#include "app/scenario.h"
#include "robot/self_filter.h"
#include "robot/sim_backend.h"
#include "test_support.h"
#include "world/urdf_import.h"

namespace ipsim::robot {
namespace {

struct Fixture {
  app::Scenario scenario =
      app::LoadScenario(ipsim::testing::ScenarioDir() + "/drawer_estimate.yaml");
  const app::RobotAction& task = *scenario.robot_action;
  SimBackend backend{scenario.object, task.robot, scenario.simulation};
  world::ArticulatedObject arm = [&] {
    world::ArticulatedObject arm = world::ReadUrdf(task.robot.arm_urdf);
    arm.X_WR = task.robot.X_WA;
    return arm;
  }();
};

double Fraction(const std::vector<std::uint8_t>& mask) {
  double n = 0;
  for (const std::uint8_t m : mask) n += m != 0;
  return n / static_cast<double>(mask.size());
}

TEST(RobotSelfFilter, MasksTheArmAndLeavesTheRestOfTheImage) {
  Fixture f;
  const common::RgbdFrame frame = *f.backend.GetRgbdFrame();
  RobotSelfFilter filter(f.arm, f.task.robot.flange_link, f.task.robot.X_FH,
                         *f.backend.GetCameraCalibration());
  const std::vector<std::uint8_t> mask = filter.Mask(f.backend.GetArmState().q, frame);
  ASSERT_EQ(mask.size(), frame.depth_m.size());
  // drawer_estimate's camera sees the forearm and the hand at the right of the image.
  EXPECT_GT(Fraction(mask), 0.02);
  EXPECT_LT(Fraction(mask), 0.4);
  // The arm at another configuration covers other pixels.
  Eigen::VectorXd q = f.backend.GetArmState().q;
  q[0] += 0.8;
  const std::vector<std::uint8_t> moved = filter.Mask(q, frame);
  int differ = 0;
  for (size_t i = 0; i < mask.size(); ++i) differ += mask[i] != moved[i];
  EXPECT_GT(differ, 1000);
}

TEST(RobotSelfFilter, SomethingInFrontOfTheArmIsNotTheArm) {
  Fixture f;
  common::RgbdFrame frame = *f.backend.GetRgbdFrame();
  RobotSelfFilter filter(f.arm, f.task.robot.flange_link, f.task.robot.X_FH,
                         *f.backend.GetCameraCalibration());
  // An occluder 15 cm from the lens covers the whole view.
  std::fill(frame.depth_m.begin(), frame.depth_m.end(), 0.15f);
  EXPECT_EQ(Fraction(filter.Mask(f.backend.GetArmState().q, frame)), 0.0);
}

TEST(RobotSelfFilter, RejectsStatesAndFramesThatDoNotFit) {
  Fixture f;
  const common::RgbdFrame frame = *f.backend.GetRgbdFrame();
  RobotSelfFilter filter(f.arm, f.task.robot.flange_link, f.task.robot.X_FH,
                         *f.backend.GetCameraCalibration());
  EXPECT_THROW(filter.Mask(Eigen::VectorXd::Zero(3), frame), std::invalid_argument);
  common::RgbdFrame small = frame;
  small.width = 320;
  EXPECT_THROW(filter.Mask(f.backend.GetArmState().q, small), std::invalid_argument);
  EXPECT_THROW(
      RobotSelfFilter(f.arm, "no_such_link", f.task.robot.X_FH, *f.backend.GetCameraCalibration()),
      std::invalid_argument);
}

}  // namespace
}  // namespace ipsim::robot
