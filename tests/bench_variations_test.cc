// The variation bench: its scenarios keep the grasp on the handle and the camera on the part,
// and a CI-sized sample runs through the estimator.

#include "app/bench_variations.h"

#include <cmath>

#include <gtest/gtest.h>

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
  // One variation of each shipped scenario: every one runs and every joint is scored.
  const VariationBenchmark bench = BenchVariations(3, 1);
  ASSERT_EQ(bench.outcomes.size(), 3u);
  for (const VariationOutcome& outcome : bench.outcomes) {
    EXPECT_EQ(outcome.status, "ok") << outcome.variation.base;
    EXPECT_FALSE(outcome.evaluation.empty()) << outcome.variation.base;
  }
  EXPECT_EQ(bench.scored, 4);  // The drawer, the door and the cabinet's two joints.
  const nlohmann::json json = ToJson(bench);
  for (const char* key : {"correct_fraction", "median_axis_error_deg", "max_axis_error_deg",
                          "max_point_error_m", "max_q_error_fraction"})
    EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_EQ(json["variations"].size(), 3u);
}

}  // namespace
}  // namespace ipsim::app
