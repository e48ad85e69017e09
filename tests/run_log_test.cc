// The interaction log of `ipsim run`: a robot run records what the robot's sensors gave its
// consumers, and the log reads back whole, matches the run's other outputs and replays.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "app/csv.h"
#include "app/png_io.h"
#include "app/run.h"
#include "app/scenario.h"
#include "robot/recording_backend.h"
#include "robot/replay_backend.h"
#include "robot/sim_backend.h"
#include "sensors/interaction_log.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;
using ipsim::testing::ReadFile;
using ipsim::testing::ScenarioDir;
using ipsim::testing::ScratchDir;

// Replaces the one occurrence of `from` in `text` by `to`.
void ReplaceOnce(std::string* text, const std::string& from, const std::string& to) {
  const size_t at = text->find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text->replace(at, from.size(), to);
}

// The shipped drawer grasp made short (a 2.15 s action, a quarter-VGA camera at 10 Hz), to keep
// the suite fast while every stream still records several times.
Scenario ShortDrawerGrasp() {
  const std::string file = ScenarioDir() + "/drawer_grasp.yaml";
  std::string text = ReadFile(file);
  ReplaceOnce(&text, "timing: {reach: 0.3, close: 0.3, move: 1.2, hold: 0.1, pressure: 1.0}",
              "timing: {reach: 0.2, close: 0.3, move: 0.5, hold: 0.05, pressure: 1.0}");
  ReplaceOnce(&text, "transfer_time: 1.0", "transfer_time: 1.1");
  ReplaceOnce(&text, "frame_rate: 2", "frame_rate: 10");
  ReplaceOnce(&text,
              "intrinsics: {width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}",
              "intrinsics: {width: 160, height: 120, fx: 131.25, fy: 131.25, cx: 79.5, cy: 59.5}");
  return ParseScenario(text, file);
}

TEST(RunLog, RobotRunWritesAnInteractionLogThatMatchesTheRunAndReplays) {
  const fs::path dir = ScratchDir("run_log");
  const Scenario scenario = ShortDrawerGrasp();
  const RunOutcome outcome = RunScenario(scenario, (dir / "run").string());
  ASSERT_EQ(outcome.summary["status"], "ok") << outcome.summary.dump(2);
  const fs::path run = outcome.run_dir;
  ASSERT_TRUE(fs::is_regular_file(run / "interaction.log"));

  const sensors::LogReadResult read = sensors::ReadInteractionLog(run / "interaction.log");
  ASSERT_FALSE(read.error.has_value()) << read.error->what();
  const sensors::InteractionLog& log = read.log;

  // The header: the scenario's camera and the arm.
  const robot::SimCamera& camera = *scenario.camera;
  EXPECT_EQ(log.header.num_arm_joints, 7);
  EXPECT_EQ(log.header.camera.intrinsics.width, 160);
  EXPECT_EQ(log.header.camera.intrinsics.fx, camera.intrinsics.fx);
  EXPECT_EQ(log.header.camera.intrinsics.cy, camera.intrinsics.cy);
  EXPECT_EQ(log.header.camera.X_WC.R, camera.X_WC.R);
  EXPECT_EQ(log.header.camera.X_WC.p, camera.X_WC.p);
  EXPECT_NE(log.header.metadata.find("drawer_grasp"), std::string::npos);

  // One RGB-D record per PNG frame pair, the same pixels.
  int rgb_files = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(run / "frames"))
    rgb_files += entry.path().filename().string().rfind("rgb_", 0) == 0;
  ASSERT_GE(log.rgbd_frames.size(), 20u);  // 10 Hz over 2.15 s.
  EXPECT_EQ(static_cast<int>(log.rgbd_frames.size()), rgb_files);
  EXPECT_EQ(outcome.summary["frames"], log.rgbd_frames.size());
  for (size_t k = 0; k < log.rgbd_frames.size(); k += 7) {
    char name[32];
    std::snprintf(name, sizeof(name), "depth_%04zu.png", k);
    int width = 0, height = 0;
    const std::vector<std::uint16_t> mm =
        ReadDepthPngMillimetres((run / "frames" / name).string(), &width, &height);
    const common::RgbdFrame& frame = log.rgbd_frames[k];
    ASSERT_EQ(width, frame.width);
    ASSERT_EQ(height, frame.height);
    int compared = 0;
    for (size_t i = 0; i < mm.size(); ++i) {
      const float d = frame.depth_m[i];
      EXPECT_EQ(mm[i], std::isfinite(d) ? static_cast<std::uint16_t>(std::round(d * 1000.0)) : 0)
          << name << " pixel " << i;
      compared += mm[i] != 0;
    }
    EXPECT_GT(compared, width * height / 10) << name;  // The cabinet, arm and hand.
  }

  // Arm state and wrench at every row of the time series, with the same values.
  const world::TimeSeries series = ReadCsv((run / "timeseries.csv").string());
  ASSERT_EQ(log.arm_states.size(), series.rows.size());
  ASSERT_EQ(log.wrenches.size(), series.rows.size());
  const int t_column = series.FindColumn("t");
  const int q_column = series.FindColumn("arm_q_j1");
  const int fz_column = series.FindColumn("ft_fz");
  ASSERT_GE(q_column, 0);
  ASSERT_GE(fz_column, 0);
  for (size_t r = 0; r < series.rows.size(); ++r) {
    EXPECT_EQ(log.arm_states[r].time, series.rows[r][t_column]);
    for (int j = 0; j < 7; ++j)
      EXPECT_EQ(log.arm_states[r].q[j], series.rows[r][q_column + j]) << "row " << r;
    EXPECT_EQ(log.wrenches[r].force_S.z(), series.rows[r][fz_column]) << "row " << r;
  }
  // The hand: opened for the reach, then closed to the action's pressure.
  ASSERT_GE(log.hand_commands.size(), 2u);
  EXPECT_EQ(log.hand_commands.front().pressure, 0.0);
  EXPECT_EQ(log.hand_commands.back().pressure, 1.0);

  // The replay gives back what the run recorded, at the recorded times.
  robot::ReplayBackend replay(run / "interaction.log");
  const std::optional<common::CameraCalibration> calibration = replay.GetCameraCalibration();
  ASSERT_TRUE(calibration.has_value());
  EXPECT_EQ(calibration->X_WC.R, camera.X_WC.R);
  EXPECT_EQ(calibration->X_WC.p, camera.X_WC.p);
  EXPECT_EQ(calibration->intrinsics.width, 160);
  const common::ArmState& middle = log.arm_states[log.arm_states.size() / 2];
  replay.AdvanceTo(middle.time);
  const common::ArmState replayed = replay.GetArmState();
  EXPECT_EQ(replayed.time, middle.time);
  EXPECT_EQ(replayed.q, middle.q);
  EXPECT_EQ(replayed.qdot, middle.qdot);
  const common::RgbdFrame& last_frame = log.rgbd_frames.back();
  replay.AdvanceTo(last_frame.time);
  const std::optional<common::RgbdFrame> frame = replay.GetRgbdFrame();
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->rgb, last_frame.rgb);
  EXPECT_EQ(replay.recorded_hand_pressure(), 1.0);
}

TEST(RunLog, ScriptedRunsWriteNoLog) {
  const fs::path dir = ScratchDir("run_log_scripted");
  const RunOutcome outcome =
      RunScenario(LoadScenario(ScenarioDir() + "/drawer.yaml"), (dir / "run").string());
  EXPECT_FALSE(fs::exists(fs::path(outcome.run_dir) / "interaction.log"));
}

TEST(RecordingBackend, RecordsWhatTheCallerSawOnceAndOnlyHandChanges) {
  const Scenario scenario = LoadScenario(ScenarioDir() + "/drawer_grasp.yaml");
  robot::SimBackend backend(scenario.object, scenario.robot_action->robot, scenario.simulation);
  EXPECT_FALSE(backend.GetCameraCalibration().has_value());
  robot::RecordingBackend recorder(backend, "test");
  EXPECT_FALSE(recorder.GetCameraCalibration().has_value());
  recorder.CommandHand(0.5);
  recorder.CommandHand(0.5);
  recorder.CommandHand(2.0);  // Taken as 1, as the hand takes it.
  recorder.GetArmState();
  recorder.GetArmState();  // The same time: nothing new.
  recorder.AdvanceTo(0.01);
  const common::ArmState state = recorder.GetArmState();
  const common::Wrench wrench = recorder.GetWristWrench();
  EXPECT_FALSE(recorder.GetRgbdFrame().has_value());
  const sensors::InteractionLog& log = recorder.log();
  ASSERT_EQ(log.hand_commands.size(), 2u);
  EXPECT_EQ(log.hand_commands[1].pressure, 1.0);
  ASSERT_EQ(log.arm_states.size(), 2u);
  EXPECT_EQ(log.arm_states[1].q, state.q);
  ASSERT_EQ(log.wrenches.size(), 1u);
  EXPECT_EQ(log.wrenches[0].force_S, wrench.force_S);
  EXPECT_TRUE(log.rgbd_frames.empty());

  // Written and replayed: a log without frames has no camera calibration.
  const fs::path file = ScratchDir("recording_backend") / "log.bin";
  robot::WriteInteractionLog(file, log);
  robot::ReplayBackend replay(file);
  EXPECT_FALSE(replay.GetCameraCalibration().has_value());
  replay.AdvanceTo(0.01);
  EXPECT_EQ(replay.GetArmState().q, state.q);
}

}  // namespace
}  // namespace ipsim::app
