// The episode loop and the demonstration backend: a plan run on a Backend with observers.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "robot/demonstration_backend.h"
#include "robot/episode.h"
#include "world/simulation.h"

namespace ipsim::robot {
namespace {

/// A drawer (one prismatic joint with stiction) and a spring pulling its front open.
world::ArticulatedObject Drawer() {
  world::ArticulatedObject object;
  object.name = "drawer";
  world::Link cabinet{"cabinet", {}, {}};
  world::Link drawer{"drawer", {}, {}};
  cabinet.shapes.push_back({world::Box{Eigen::Vector3d(0.4, 0.4, 0.4)}, {}, std::nullopt});
  drawer.shapes.push_back({world::Box{Eigen::Vector3d(0.3, 0.3, 0.1)}, {}, std::nullopt});
  drawer.inertial.mass = 2.0;
  object.links = {cabinet, drawer};
  world::Joint slide;
  slide.name = "slide";
  slide.type = common::JointType::kPrismatic;
  slide.parent = "cabinet";
  slide.child = "drawer";
  slide.axis_J = -Eigen::Vector3d::UnitX();
  slide.limits = common::JointLimits{0.0, 0.35};
  slide.friction = {2.0, 1.0, 0.0};
  object.joints = {slide};
  return object;
}

std::vector<world::Interaction> Pull() {
  world::PulledSpring spring;
  spring.link = "drawer";
  spring.stiffness = 300.0;
  spring.damping = 5.0;
  spring.times = {0.0, 0.2, 1.0};
  spring.p_WA = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d(-0.2, 0, 0)};
  return {spring};
}

world::SimulationSettings Settings() {
  world::SimulationSettings settings;
  settings.duration = 1.2;
  settings.report_interval = 0.01;
  return settings;
}

/// Records every call.
class TimeRecorder : public EpisodeObserver {
 public:
  void OnStep(double time, Backend& backend) override {
    times.push_back(time);
    EXPECT_EQ(time, backend.Now());
  }
  std::vector<double> times;
};

TEST(EpisodeLoop, WatchPlanCallsEveryObserverAtEveryStepUpToTheDuration) {
  DemonstrationBackend backend(Drawer(), Pull(), Settings(), std::nullopt);
  TimeRecorder every_step, every_tenth_second;
  EveryPeriod gate(0.1, every_tenth_second);
  const EpisodeResult result = RunEpisode(backend, WatchPlan{1.2, 0.01}, {&every_step, &gate});
  EXPECT_EQ(result.status, ExecutionResult::Status::kOk);
  ASSERT_EQ(every_step.times.size(), 121u);  // t = 0 and 120 steps.
  EXPECT_EQ(every_step.times.front(), 0.0);
  EXPECT_DOUBLE_EQ(every_step.times.back(), 1.2);
  EXPECT_DOUBLE_EQ(result.end_time, 1.2);
  ASSERT_EQ(every_tenth_second.times.size(), 13u);  // 0, 0.1, ..., 1.2.
  for (size_t k = 0; k < every_tenth_second.times.size(); ++k)
    EXPECT_NEAR(every_tenth_second.times[k], 0.1 * k, 1e-9);
}

TEST(EpisodeLoop, RejectsAPlanWithoutDurationOrArm) {
  DemonstrationBackend backend(Drawer(), Pull(), Settings(), std::nullopt);
  EXPECT_THROW(RunEpisode(backend, WatchPlan{0.0, 0.01}, {}), std::invalid_argument);
  EXPECT_THROW(RunEpisode(backend, RobotActionPlan{}, {}), std::invalid_argument);
}

// Stepping the demonstration to the report times gives the bits of a whole Simulate() run, so
// that `ipsim run` keeps its results on the episode loop.
TEST(DemonstrationBackend, SteppedToTheReportTimesItGivesTheBitsOfSimulate) {
  const world::SimulationResult whole = world::Simulate(Drawer(), Pull(), Settings());
  DemonstrationBackend backend(Drawer(), Pull(), Settings(), std::nullopt);
  std::vector<std::vector<double>> rows;
  class Sampler : public EpisodeObserver {
   public:
    Sampler(DemonstrationBackend& b, std::vector<std::vector<double>>& r) : b_(b), r_(r) {}
    void OnStep(double, Backend&) override { r_.push_back(b_.SampleObject()); }

   private:
    DemonstrationBackend& b_;
    std::vector<std::vector<double>>& r_;
  } sampler(backend, rows);
  RunEpisode(backend, WatchPlan{1.2, 0.01}, {&sampler});
  EXPECT_EQ(backend.ObjectColumns(), whole.series.columns);
  ASSERT_EQ(rows.size(), whole.series.rows.size());
  for (size_t r = 0; r < rows.size(); ++r) ASSERT_EQ(rows[r], whole.series.rows[r]) << "row " << r;
  const world::SimulationResult stepped = backend.Outcome();
  EXPECT_EQ(stepped.steps, whole.steps);
  EXPECT_EQ(stepped.events, whole.events);
  ASSERT_EQ(stepped.joints.size(), 1u);
  EXPECT_EQ(stepped.joints[0].breakaways, whole.joints[0].breakaways);
  EXPECT_GT(stepped.joints[0].final_q, 0.1);  // The spring did open the drawer.
}

TEST(DemonstrationBackend, HasNoArmNoHandAndAnUnloadedWrist) {
  DemonstrationBackend backend(Drawer(), Pull(), Settings(), std::nullopt);
  EXPECT_EQ(backend.num_arm_joints(), 0);
  EXPECT_EQ(backend.GetArmState().q.size(), 0);
  EXPECT_THROW(backend.CommandHand(1.0), BackendError);
  EXPECT_THROW(backend.CommandArm({Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)}),
               std::invalid_argument);
  EXPECT_EQ(backend.GetWristWrench().force_S, Eigen::Vector3d::Zero());
  EXPECT_FALSE(backend.GetRgbdFrame().has_value());
  EXPECT_FALSE(backend.GetCameraCalibration().has_value());
}

TEST(DemonstrationBackend, ItsCameraSeesTheObjectMove) {
  SimCamera camera;
  // At x = -1.2 m looking along +x (z_C = x_W), y_C down (-z_W), x_C = y_C x z_C = -y_W.
  camera.X_WC.p = Eigen::Vector3d(-1.2, 0.0, 0.0);
  camera.X_WC.R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  camera.intrinsics.width = 160;
  camera.intrinsics.height = 120;
  camera.intrinsics.fx = camera.intrinsics.fy = 130.0;
  camera.intrinsics.cx = 79.5;
  camera.intrinsics.cy = 59.5;
  camera.noise.enabled = false;
  camera.room.reset();
  DemonstrationBackend backend(Drawer(), Pull(), Settings(), camera);
  ASSERT_TRUE(backend.GetCameraCalibration().has_value());
  const std::optional<common::RgbdFrame> before = backend.GetRgbdFrame();
  backend.AdvanceTo(1.2);
  backend.SampleObject();  // The outcome's final q is that of the latest sample.
  const std::optional<common::RgbdFrame> after = backend.GetRgbdFrame();
  ASSERT_TRUE(before && after);
  EXPECT_EQ(after->time, 1.2);
  // At rest the centre pixel sees the cabinet's face (x = -0.2 m, 1 m away); opened by q, the
  // drawer's front (x = -0.15 m - q) stands in front of it.
  const float z0 = before->depth(80, 60), z1 = after->depth(80, 60);
  ASSERT_TRUE(std::isfinite(z0) && std::isfinite(z1));
  const double opening = backend.Outcome().joints[0].final_q;
  ASSERT_GT(opening, 0.1);
  EXPECT_NEAR(z0, 1.0, 1e-3);
  EXPECT_NEAR(z1, 1.05 - opening, 1e-3);
}

}  // namespace
}  // namespace ipsim::robot
