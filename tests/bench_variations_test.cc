// The variation bench: its scenarios keep the grasp on the handle and the camera on the part,
// and a CI-sized sample runs through the estimator.

#include "app/bench_variations.h"

#include <cmath>
#include <filesystem>
#include <optional>

#include <gtest/gtest.h>

#include "app/recorded_episode_io.h"
#include "app/run.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

Scenario Shipped(const std::string& name) {
  return LoadScenario(ShippedScenarioDir() + "/" + name + ".yaml");
}

/// The grasp's position in the frame of the link it holds, at rest.
Eigen::Vector3d GraspOnLink(const Scenario& s) {
  const int link = s.object.FindLink(s.object.joints[s.robot_action->joint_index].child);
  return world::LinkPosesAtRest(s.object)[link].inverse() * s.robot_action->action.X_WG.p;
}

/// The bar handle's centre (the link's first cylinder) in its link's frame.
Eigen::Vector3d BarOnLink(const Scenario& s) {
  const world::Link& link =
      s.object.links[s.object.FindLink(s.object.joints[s.robot_action->joint_index].child)];
  for (const world::Shape& shape : link.shapes)
    if (std::holds_alternative<world::Cylinder>(shape.geometry)) return shape.X_LG.p;
  return Eigen::Vector3d::Constant(NAN);
}

TEST(Variations, SamplesCycleThroughTheThreeShippedScenariosWithinTheirRanges) {
  const std::vector<Variation> variations = SampleVariations(9, 3);
  ASSERT_EQ(variations.size(), 9u);
  for (size_t i = 0; i < variations.size(); ++i) {
    const Variation& v = variations[i];
    EXPECT_EQ(v.base, std::vector<std::string>(
                          {"drawer_estimate", "door_estimate", "cabinet_demo"})[i % 3]);
    EXPECT_GE(v.camera_distance, 1.0);
    EXPECT_LE(v.camera_distance, 2.5);
    EXPECT_LE(std::abs(v.camera_azimuth_deg), 60.0);
    EXPECT_LE(std::abs(v.object_yaw_deg), 30.0);
    EXPECT_GE(v.object_raise_m, 0.0);
    EXPECT_LE(v.object_raise_m, 0.25);
    EXPECT_GE(v.light_ambient, 0.15);
    EXPECT_LE(v.light_ambient + v.light_diffuse, 1.35);
    EXPECT_LE(v.light_off_axis_deg, 60.0);
  }
  EXPECT_EQ(SampleVariations(9, 3)[4].camera_distance, variations[4].camera_distance);
}

TEST(Variations, AMirroredNarrowerDoorKeepsTheGraspOnItsHandle) {
  const Scenario door = Shipped("door_estimate");
  Variation v;
  v.base = "door_estimate";
  v.width_scale = 0.7;
  v.handle_scale = 1.2;
  v.hinge_mirrored = true;
  v.object_yaw_deg = 20.0;
  const Scenario varied = ApplyVariation(door, v);
  // The hinge moved to the other side of the cabinet, 0.7 times as far from its centre.
  EXPECT_NEAR(varied.object.joints[0].X_PJ.p.y(), -0.7 * door.object.joints[0].X_PJ.p.y(), 1e-12);
  // The grasp holds the bar where it held it before (the bar's centre: same offset from it).
  EXPECT_LT((GraspOnLink(varied) - BarOnLink(varied)).norm() -
                (GraspOnLink(door) - BarOnLink(door)).norm(),
            1e-9);
  // The door still opens outwards: the grasp moves away from the cabinet (-x of its root) as q
  // grows.
  const common::JointModel joint = robot::GroundTruthJointModel(varied.object, 0);
  const Eigen::Vector3d p = varied.robot_action->action.X_WG.p;
  const Eigen::Vector3d moved =
      joint.point_W + Eigen::AngleAxisd(0.3, joint.axis_W) * (p - joint.point_W);
  EXPECT_GT((varied.object.X_WR.inverse() * p).x() - (varied.object.X_WR.inverse() * moved).x(),
            0.0);
}

TEST(Variations, TheCameraLooksAtTheHandleFromTheAskedDistance) {
  Variation v;
  v.base = "drawer_estimate";
  v.camera_distance = 2.2;
  v.camera_azimuth_deg = 50.0;
  v.camera_elevation_deg = 20.0;
  v.qvga = true;
  const Scenario varied = ApplyVariation(Shipped("drawer_estimate"), v);
  const common::Pose& X_WC = varied.camera->X_WC;
  const Eigen::Vector3d p_C = X_WC.inverse() * varied.robot_action->action.X_WG.p;
  EXPECT_NEAR(p_C.z(), 2.2, 1e-9);
  EXPECT_NEAR(p_C.x(), 0.0, 1e-9);
  EXPECT_NEAR(p_C.y(), 0.0, 1e-9);
  EXPECT_EQ(varied.camera->intrinsics.width, 320);
  EXPECT_NEAR(std::asin(-X_WC.R.col(2).z()), 20.0 * M_PI / 180.0, 1e-9);
}

TEST(Variations, ARaisedObjectKeepsItsGraspAndTheRoomTakesTheLighting) {
  const Scenario drawer = Shipped("drawer_estimate");
  Variation v;
  v.base = "drawer_estimate";
  v.object_raise_m = 0.2;
  v.light_ambient = 0.2;
  v.light_diffuse = 0.5;
  v.light_off_axis_deg = 90.0;
  v.light_turn_deg = 0.0;
  const Scenario varied = ApplyVariation(drawer, v);
  EXPECT_NEAR(varied.object.X_WR.p.z() - drawer.object.X_WR.p.z(), 0.2, 1e-12);
  EXPECT_LT((GraspOnLink(varied) - GraspOnLink(drawer)).norm(), 1e-9);
  // The robot's base stays on the floor.
  EXPECT_EQ(varied.robot_action->robot.X_WA.p, drawer.robot_action->robot.X_WA.p);
  ASSERT_TRUE(varied.camera->room.has_value());
  const sensors::Lighting& light = varied.camera->room->lighting;
  EXPECT_EQ(light.ambient, 0.2);
  EXPECT_EQ(light.diffuse, 0.5);
  EXPECT_NEAR((light.direction_C - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
}

TEST(Variations, ACiSizedSampleRunsThroughTheEstimator) {
  // One variation of each shipped scenario: every one runs and every joint is scored; run again
  // on its recordings, it reads them back and scores the same.
  VariationBenchOptions options;
  options.count = 3;
  options.recording_dir = testing::ScratchDir("variation_recordings").string();
  const VariationBenchmark bench = BenchVariations(options);
  ASSERT_EQ(bench.outcomes.size(), 3u);
  for (const VariationOutcome& outcome : bench.outcomes) {
    EXPECT_EQ(outcome.status, "ok") << outcome.variation.base;
    EXPECT_FALSE(outcome.evaluation.empty()) << outcome.variation.base;
    EXPECT_FALSE(outcome.recorded) << outcome.variation.base;
  }
  EXPECT_EQ(bench.scored, 4);  // The drawer, the door and the cabinet's two joints.
  const nlohmann::json json = ToJson(bench);
  for (const char* key : {"correct_fraction", "median_axis_error_deg", "max_axis_error_deg",
                          "max_point_error_m", "max_q_error_fraction", "meets_targets_fraction"})
    EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_EQ(json["variations"].size(), 3u);

  const VariationBenchmark again = BenchVariations(options);
  for (const VariationOutcome& outcome : again.outcomes)
    EXPECT_TRUE(outcome.recorded) << outcome.variation.base;
  EXPECT_EQ(ToJson(again).dump(), json.dump());
}

TEST(Variations, TheTableHasARowPerScoredJointAndOnePerUnscoredVariation) {
  VariationBenchmark bench;
  VariationOutcome door;
  door.index = 4;
  door.variation.base = "door_estimate";
  door.variation.qvga = true;
  door.status = "ok";
  door.evaluation["door_hinge"] = {{"true_type", "revolute"},
                                   {"type", "revolute"},
                                   {"axis_error_deg", 0.5},
                                   {"point_error_m", 0.012},
                                   {"q_error_fraction_of_travel", -0.03},
                                   {"meets_targets", false}};
  VariationOutcome drawer;
  drawer.index = 5;
  drawer.variation.base = "drawer_estimate";
  drawer.status = "ok";
  drawer.evaluation["drawer_slide"] = {{"true_type", "prismatic"}, {"type", "rigid"}};
  VariationOutcome unreachable;
  unreachable.index = 6;
  unreachable.variation.base = "cabinet_demo";
  unreachable.status = "infeasible";
  bench.outcomes = {door, drawer, unreachable};
  bench.scored = 2;
  bench.correct_fraction = 0.5;

  const std::string table = ToTable(bench);
  std::vector<std::string> lines;
  for (size_t start = 0, end; (end = table.find('\n', start)) != std::string::npos; start = end + 1)
    lines.push_back(table.substr(start, end - start));
  ASSERT_EQ(lines.size(), 5u) << table;  // Header, three rows, summary.
  EXPECT_NE(lines[1].find("320x240"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("0.012"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find(" -3 "), std::string::npos) << lines[1];  // Per cent of travel.
  EXPECT_NE(lines[1].find("missed"), std::string::npos) << lines[1];
  EXPECT_NE(lines[2].find("rigid"), std::string::npos) << lines[2];
  EXPECT_NE(lines[3].find("infeasible"), std::string::npos) << lines[3];
  EXPECT_NE(lines[4].find("correct type 50.0 %"), std::string::npos) << lines[4];
}

TEST(Variations, TheEstimateFromARecordingIsTheLiveEstimate) {
  Variation v;
  v.base = "drawer_estimate";
  v.qvga = true;  // Small frames: the test stays quick.
  const Scenario scenario = ApplyVariation(Shipped(v.base), v);
  const EstimateResult live = EstimateFromScenario(scenario, {});
  const RecordedEpisode recording = RecordScenario(scenario, {});
  ASSERT_EQ(recording.frames.size(), live.frames.size());
  ASSERT_EQ(recording.robot_pixels.size(), recording.frames.size());
  const EstimateResult replayed = EstimateFromRecording(scenario, recording);
  EXPECT_EQ(replayed.episode_status, live.episode_status);
  EXPECT_EQ(replayed.evaluation.dump(), live.evaluation.dump());
  EXPECT_EQ(ToJson(replayed.belief).dump(), ToJson(live.belief).dump());
}

RecordedEpisode SmallRecording() {
  RecordedEpisode recording;
  recording.camera.intrinsics.width = 4;
  recording.camera.intrinsics.height = 2;
  recording.camera.X_WC.p = {0.1, 0.2, 0.3};
  for (int i = 0; i < 2; ++i) {
    common::RgbdFrame frame;
    frame.time = 0.04 * i;
    frame.width = 4;
    frame.height = 2;
    frame.rgb.assign(24, static_cast<std::uint8_t>(10 + i));
    frame.depth_m.assign(8, 1.5f);
    frame.depth_m[3] = std::nanf("");
    recording.frames.push_back(frame);
    recording.robot_pixels.push_back(i == 0 ? std::vector<std::uint8_t>{}
                                            : std::vector<std::uint8_t>(8, 1));
  }
  world::JointOutcome joint;
  joint.name = "slide";
  joint.final_q = 0.3;
  joint.breakaway_time = 0.5;
  recording.joints.push_back(joint);
  estimator::WristSample sample;
  sample.time = 0.002;
  sample.X_WS.p = Eigen::Vector3d(0.9, -0.2, 0.7);
  sample.wrench.force_S = Eigen::Vector3d(0.1, -2.1, 0.4);
  sample.wrench.torque_S = Eigen::Vector3d(0.01, 0.0, -0.02);
  recording.wrist = {sample, sample};
  recording.wrist[1].time = 0.004;
  recording.status = "ok";
  return recording;
}

TEST(RecordedEpisodeFile, ReadsBackWhatWasWritten) {
  const std::filesystem::path file = testing::ScratchDir("recorded_episode") / "a.rec";
  const RecordedEpisode written = SmallRecording();
  WriteRecordedEpisode(file, written);
  const std::optional<RecordedEpisode> read = ReadRecordedEpisode(file);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->camera.intrinsics.width, 4);
  EXPECT_EQ(read->camera.X_WC.p, written.camera.X_WC.p);
  ASSERT_EQ(read->frames.size(), 2u);
  EXPECT_EQ(read->frames[1].rgb, written.frames[1].rgb);
  EXPECT_TRUE(std::isnan(read->frames[0].depth_m[3]));
  EXPECT_EQ(read->frames[1].depth_m[0], 1.5f);
  EXPECT_EQ(read->robot_pixels, written.robot_pixels);
  ASSERT_EQ(read->wrist.size(), 2u);
  EXPECT_EQ(read->wrist[1].time, 0.004);
  EXPECT_EQ(read->wrist[0].X_WS.p, written.wrist[0].X_WS.p);
  EXPECT_EQ(read->wrist[0].wrench.force_S, written.wrist[0].wrench.force_S);
  EXPECT_EQ(read->wrist[0].wrench.torque_S, written.wrist[0].wrench.torque_S);
  ASSERT_EQ(read->joints.size(), 1u);
  EXPECT_EQ(read->joints[0].name, "slide");
  EXPECT_EQ(read->joints[0].final_q, 0.3);
  EXPECT_EQ(read->joints[0].breakaway_time, std::optional<double>(0.5));
  EXPECT_EQ(read->status, "ok");
}

TEST(RecordedEpisodeFile, AMissingDamagedOrForeignFileReadsAsAbsent) {
  const std::filesystem::path dir = testing::ScratchDir("recorded_episode_bad");
  EXPECT_FALSE(ReadRecordedEpisode(dir / "none.rec").has_value());
  testing::WriteFile(dir / "foreign.rec", "not a recording at all\n");
  EXPECT_FALSE(ReadRecordedEpisode(dir / "foreign.rec").has_value());
  // A file cut short (an interrupted copy) is damage.
  WriteRecordedEpisode(dir / "whole.rec", SmallRecording());
  const std::string bytes = testing::ReadFile(dir / "whole.rec");
  testing::WriteFile(dir / "cut.rec", bytes.substr(0, bytes.size() / 2));
  EXPECT_FALSE(ReadRecordedEpisode(dir / "cut.rec").has_value());
}

}  // namespace
}  // namespace ipsim::app
