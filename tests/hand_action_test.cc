// The soft hand executing the paper's three-phase action on the shipped drawer and door.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "app/scenario.h"
#include "robot/action.h"
#include "test_support.h"
#include "world/hand_object_simulation.h"

namespace ipsim::robot {
namespace {

world::ArticulatedObject ShippedObject(const std::string& name) {
  return app::LoadScenario(ipsim::testing::ScenarioDir() + "/" + name + ".yaml").object;
}

world::SimulationSettings HandSettings(double duration) {
  world::SimulationSettings settings;
  settings.duration = duration;
  settings.report_interval = 0.01;
  settings.integrator.type = world::IntegratorType::kCpodes;
  settings.integrator.accuracy = 1e-2;
  settings.integrator.max_step = 0.01;
  return settings;
}

/// A hook grasp of the bar handle at p_W_bar (axis along `bar_axis_W`, approached along +x) on
/// `object`'s joint 0, executed in the hand-object world with the default timing.
world::HandSimulationResult SimulateHandleGrasp(const world::ArticulatedObject& object,
                                                const Eigen::Vector3d& p_W_bar,
                                                const Eigen::Vector3d& bar_axis_W) {
  const Action action = HookGrasp(p_W_bar, bar_axis_W, Eigen::Vector3d::UnitX(), 0.01);
  const ActionTiming timing;
  return world::SimulateHandOnObject(object, world::SoftHandDescription{},
                                     PlanAction(action, GroundTruthJointModel(object, 0), timing),
                                     HandSettings(timing.Duration()));
}

TEST(HandAction, HandleGraspOpensTheDrawer) {
  const auto result = SimulateHandleGrasp(
      ShippedObject("drawer"), Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY());
  ASSERT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  EXPECT_GE(result.joints[0].final_q, 0.2);
}

TEST(HandAction, HandleGraspOpensTheDoor) {
  // The vertical bar handle: hand x along world z, fingers towards -y.
  const auto result = SimulateHandleGrasp(ShippedObject("door"), Eigen::Vector3d(0.95, -0.17, 0.4),
                                          Eigen::Vector3d::UnitZ());
  ASSERT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  EXPECT_GE(result.joints[0].final_q, 0.5);
}

/// The opening of joint 0 (its final value less its least) under the selector's reduced world
/// (the bench's timing: no reach, no hold) for the nominal hook grasp of the bar at p_W_bar.
double NominalHookGraspOpening(const std::string& object_name, const Eigen::Vector3d& p_W_bar,
                               const Eigen::Vector3d& bar_axis_W, world::IntegratorType type,
                               double accuracy) {
  const world::ArticulatedObject object = ShippedObject(object_name);
  ActionTiming timing;
  timing.reach = 0.0;
  timing.hold = 0.0;
  world::SimulationSettings settings = HandSettings(timing.Duration());
  settings.report_interval = 0.05;
  settings.integrator.type = type;
  settings.integrator.accuracy = accuracy;
  const Action action = HookGrasp(p_W_bar, bar_axis_W, Eigen::Vector3d::UnitX(), 0.01);
  const world::HandSimulationResult result = world::SimulateHandOnObject(
      object, world::SoftHandDescription{},
      PlanAction(action, GroundTruthJointModel(object, 0), timing), settings);
  EXPECT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  return result.joints.at(0).final_q - result.joints.at(0).min_q;
}

// The selector may simulate with the project's CVODE driver instead of CPodes: at the selector's
// accuracy it must open the drawer and the door as CPodes does when held to 1e-6.
TEST(HandAction, CvodeAtSelectorAccuracyOpensTheDrawerAsCpodesAt1em6) {
  const Eigen::Vector3d p_W_bar(0.94, 0.0, 0.675);
  const double reference = NominalHookGraspOpening("drawer", p_W_bar, Eigen::Vector3d::UnitY(),
                                                   world::IntegratorType::kCpodes, 1e-6);
  const double cvode = NominalHookGraspOpening("drawer", p_W_bar, Eigen::Vector3d::UnitY(),
                                               world::IntegratorType::kSundialsCvode, 1e-2);
  EXPECT_GE(reference, 0.2);
  EXPECT_NEAR(cvode, reference, 1e-3);
}

TEST(HandAction, CvodeAtSelectorAccuracyOpensTheDoorAsCpodesAt1em6) {
  const Eigen::Vector3d p_W_bar(0.95, -0.17, 0.4);
  const double reference = NominalHookGraspOpening("door", p_W_bar, Eigen::Vector3d::UnitZ(),
                                                   world::IntegratorType::kCpodes, 1e-6);
  const double cvode = NominalHookGraspOpening("door", p_W_bar, Eigen::Vector3d::UnitZ(),
                                               world::IntegratorType::kSundialsCvode, 1e-2);
  EXPECT_GE(reference, 0.5);
  EXPECT_NEAR(cvode, reference, 0.01);
}

TEST(HandAction, PushOnTheWrongSideOfTheDoorSlipsOff) {
  // A push frame on the door's outer face cannot pull the door open: the hand must come away and
  // leave the door shut rather than drag it along.
  const world::ArticulatedObject door = ShippedObject("door");
  Action action;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  R.col(1) = R.col(2).cross(R.col(0));
  action.X_WG.R = R;
  action.X_WG.p = Eigen::Vector3d(0.98 - 0.002, -0.02, 0.4);  // On the leaf, between its handle
  action.approach_W = R.col(2);                               // and its hinge.
  ActionTiming timing;
  const auto result = world::SimulateHandOnObject(
      door, world::SoftHandDescription{},
      PlanAction(action, GroundTruthJointModel(door, 0), timing), HandSettings(timing.Duration()));
  ASSERT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  EXPECT_LT(std::abs(result.joints[0].final_q), 0.01);
  EXPECT_EQ(result.series.rows.back()[result.series.FindColumn("contacts")], 0.0);
}

/// The shipped drawer with room above its front (the cabinet's top raised by 10 cm) so that the
/// fingers can hook over the front's top edge, and with the given friction.
world::ArticulatedObject OpenTopDrawer(double stiction, double kinetic) {
  world::ArticulatedObject drawer = ShippedObject("drawer");
  world::Link& cabinet = drawer.links[drawer.FindLink("cabinet")];
  for (world::Shape& shape : cabinet.shapes)
    if (shape.X_LG.p.z() > 0.7) shape.X_LG.p.z() += 0.10;
  drawer.joints[0].friction = {stiction, kinetic, 0.0};
  return drawer;
}

/// Fingers over the top edge of the drawer's front, curling into the drawer.
Action EdgeGrasp() {
  Action action;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitY();
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  action.X_WG.R = R;
  // Front face at x = 0.98, top edge at z = 0.77: the finger roots 1.5 cm above the edge.
  action.X_WG.p = Eigen::Vector3d(0.975, 0.0, 0.77 + 0.015 - 0.05);
  action.approach_W = R.col(2);
  return action;
}

TEST(HandAction, EdgeGraspOpensALightDrawer) {
  const world::ArticulatedObject drawer = OpenTopDrawer(1.0, 0.5);
  ActionTiming timing;
  const auto result =
      world::SimulateHandOnObject(drawer, world::SoftHandDescription{},
                                  PlanAction(EdgeGrasp(), GroundTruthJointModel(drawer, 0), timing),
                                  HandSettings(timing.Duration()));
  ASSERT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  EXPECT_GE(result.joints[0].final_q, 0.2);
}

TEST(HandAction, EdgeGraspSlipsOffAHeavyDrawer) {
  // A filled drawer: 40 N to break it loose, more than the fingers' hook can hold.
  const world::ArticulatedObject drawer = OpenTopDrawer(40.0, 20.0);
  ActionTiming timing;
  const auto result =
      world::SimulateHandOnObject(drawer, world::SoftHandDescription{},
                                  PlanAction(EdgeGrasp(), GroundTruthJointModel(drawer, 0), timing),
                                  HandSettings(timing.Duration()));
  ASSERT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  EXPECT_LT(result.joints[0].final_q, 0.01);
  // The hand ends where it was commanded, off the drawer: it slipped, nothing dragged it along.
  const auto& last = result.series.rows.back();
  EXPECT_EQ(last[result.series.FindColumn("contacts")], 0.0);
}

}  // namespace
}  // namespace ipsim::robot
