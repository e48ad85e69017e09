// The robot's self-filter: the arm's pixels, found from its measured joint angles alone.

#include <gtest/gtest.h>

#include <algorithm>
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
  SimBackend backend{scenario.object, task.robot, scenario.simulation, scenario.camera};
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

/// The robot's true silhouette in the scenario camera with the arm at `q`: the pixels whose depth
/// changes when the simulated robot (arm and hand, as the simulator draws them) is taken out of
/// the scene by moving its base 100 m below the floor, both rendered without depth noise. This
/// is the simulator's own rendering, independent of the self-filter's model of the arm.
std::vector<std::uint8_t> TrueRobotSilhouette(const Fixture& f, const Eigen::VectorXd& q) {
  SimRobotDescription robot = f.task.robot;
  robot.q0 = q;
  SimCamera camera = *f.scenario.camera;
  camera.noise.enabled = false;
  const common::RgbdFrame with_robot =
      *SimBackend(f.scenario.object, robot, f.scenario.simulation, camera).GetRgbdFrame();
  robot.X_WA.p.z() -= 100.0;
  const common::RgbdFrame without_robot =
      *SimBackend(f.scenario.object, robot, f.scenario.simulation, camera).GetRgbdFrame();
  std::vector<std::uint8_t> silhouette(with_robot.depth_m.size(), 0);
  for (size_t i = 0; i < silhouette.size(); ++i) {
    const float a = with_robot.depth_m[i];
    const float b = without_robot.depth_m[i];
    silhouette[i] = std::isfinite(a) != std::isfinite(b) || (std::isfinite(a) && a != b);
  }
  return silhouette;
}

/// `mask` grown by a square of radius `r` pixels.
std::vector<std::uint8_t> Dilate(const std::vector<std::uint8_t>& mask, int width, int height,
                                 int r) {
  std::vector<std::uint8_t> out(mask.size(), 0);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      if (!mask[static_cast<size_t>(v) * width + u]) continue;
      for (int dv = std::max(0, v - r); dv <= std::min(height - 1, v + r); ++dv) {
        for (int du = std::max(0, u - r); du <= std::min(width - 1, u + r); ++du) {
          out[static_cast<size_t>(dv) * width + du] = 1;
        }
      }
    }
  }
  return out;
}

TEST(RobotSelfFilter, MaskCoversTheArmsTrueSilhouetteAndLittleElse) {
  Fixture f;
  RobotSelfFilter filter(f.arm, f.task.robot.flange_link, f.task.robot.X_FH,
                         *f.backend.GetCameraCalibration());
  const SelfFilterOptions options;  // The filter's defaults, as constructed above.
  // The scenario's start pose and two others in which the camera sees the arm elsewhere.
  std::vector<Eigen::VectorXd> poses(3, f.task.robot.q0);
  poses[1][0] += 0.3;
  poses[1][3] -= 0.4;
  poses[2][1] -= 0.3;
  poses[2][5] += 0.5;
  for (size_t k = 0; k < poses.size(); ++k) {
    SCOPED_TRACE("pose " + std::to_string(k));
    const Eigen::VectorXd& q = poses[k];
    const std::vector<std::uint8_t> truth = TrueRobotSilhouette(f, q);
    // The filter sees what the estimator sees: the frame with its depth noise.
    SimRobotDescription robot = f.task.robot;
    robot.q0 = q;
    const common::RgbdFrame frame =
        *SimBackend(f.scenario.object, robot, f.scenario.simulation, f.scenario.camera)
             .GetRgbdFrame();
    const std::vector<std::uint8_t> mask = filter.Mask(q, frame);
    ASSERT_EQ(mask.size(), truth.size());
    size_t truth_pixels = 0, covered = 0, masked = 0;
    for (size_t i = 0; i < mask.size(); ++i) {
      truth_pixels += truth[i];
      covered += truth[i] && mask[i];
      masked += mask[i];
    }
    // The robot must be in view for the test to mean anything (measured: 11 000 to 21 000 of
    // the 307 200 pixels in these poses).
    ASSERT_GT(truth_pixels, 5000u);
    // Every pixel of the true silhouette is masked (measured: all of them in each pose).
    EXPECT_GE(static_cast<double>(covered) / static_cast<double>(truth_pixels), 0.99);
    // Masked pixels far from the silhouette, as a fraction of the mask. The mask grows by the
    // filter's dilation (6 px) and draws a box for the hand that is larger than the simulated
    // palm and fingers, so it reaches beyond the silhouette by design; measured in these poses:
    // 5.0 to 7.5 % beyond 10 px, 0.06 to 1.2 % beyond 20 px, nothing beyond 30 px.
    const auto stray_fraction = [&](int radius) {
      const std::vector<std::uint8_t> near = Dilate(truth, frame.width, frame.height, radius);
      size_t stray = 0;
      for (size_t i = 0; i < mask.size(); ++i) stray += mask[i] && !near[i];
      return static_cast<double>(stray) / static_cast<double>(masked);
    };
    EXPECT_LE(stray_fraction(options.dilate_px + 4), 0.10);
    EXPECT_LE(stray_fraction(20), 0.025);
    EXPECT_EQ(stray_fraction(30), 0.0);
  }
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
