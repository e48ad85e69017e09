// The soft hand executing the paper's three-phase action on the shipped drawer and door.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "app/scenario.h"
#include "robot/action.h"
#include "test_support.h"
#include "world/hand_object_simulation.h"
#include "world/hand_object_stepper.h"
#include "world/mesh_io.h"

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

// ---- SimulateAction: the selector's question, answered early where the answer is known.

/// The settings the selector simulates with, reporting (and deciding) every 50 ms: CPodes at
/// accuracy 1e-2 in the Simbody world, or the fixed 1-ms implicit-Euler steps of the project's
/// own hand-object stepper.
world::SimulationSettings SelectorSettings(world::IntegratorType type) {
  world::SimulationSettings settings = HandSettings(ActionTiming{}.Duration());
  settings.report_interval = 0.05;
  settings.integrator.type = type;
  if (type == world::IntegratorType::kImplicitEuler) settings.integrator.max_step = 1e-3;
  return settings;
}

/// Both of the selector's simulators answer the selector's question alike.
class SimulateAction : public ::testing::TestWithParam<world::IntegratorType> {
 protected:
  world::SimulationSettings Settings() const { return SelectorSettings(GetParam()); }
};

std::string IntegratorName(const ::testing::TestParamInfo<world::IntegratorType>& info) {
  std::string name = world::ToString(info.param);
  std::erase(name, '-');
  return name;
}

world::ActionRollout HookRollout(const world::ArticulatedObject& object,
                                 const Eigen::Vector3d& p_W_bar, const Eigen::Vector3d& bar_axis_W,
                                 double height_in_hand = 0.065) {
  return PlanRollout(HookGrasp(p_W_bar, bar_axis_W, Eigen::Vector3d::UnitX(), 0.01, height_in_hand),
                     GroundTruthJointModel(object, 0), 0, ActionTiming{});
}

/// SimulateAction with and without early decisions: the same status and Δq within
/// max(1 mm, 5 % of the travel) (revolute: 0.01 rad or 5 %), the early one no later.
void ExpectEarlyDecisionMatchesFullRun(const world::ArticulatedObject& object,
                                       const world::ActionRollout& rollout,
                                       world::ActionStatus expected,
                                       const world::SimulationSettings& settings) {
  world::ActionDecisionOptions full;
  full.decide_early = false;
  const world::ActionOutcome early =
      world::SimulateAction(object, world::SoftHandDescription{}, rollout, settings);
  const world::ActionOutcome whole =
      world::SimulateAction(object, world::SoftHandDescription{}, rollout, settings, full);
  EXPECT_EQ(whole.status, expected) << world::ToString(whole.status) << " " << whole.message;
  EXPECT_EQ(early.status, whole.status) << world::ToString(early.status);
  const double travel = std::abs(rollout.q_goal - object.joints[0].q0);
  const double floor = object.joints[0].type == common::JointType::kRevolute ? 0.01 : 0.001;
  EXPECT_NEAR(early.goal_delta_q, whole.goal_delta_q, std::max(floor, 0.05 * travel));
  EXPECT_LE(early.end_time, whole.end_time);
  EXPECT_FALSE(whole.decided_early);
  EXPECT_DOUBLE_EQ(whole.end_time, settings.duration);
}

TEST_P(SimulateAction, HookGraspMovesTheDrawerToItsLimitAndStopsThere) {
  const world::ArticulatedObject drawer = ShippedObject("drawer");
  const world::ActionRollout rollout =
      HookRollout(drawer, Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY());
  EXPECT_EQ(rollout.q_goal, 0.35);  // The far end of the range.
  const world::ActionOutcome outcome =
      world::SimulateAction(drawer, world::SoftHandDescription{}, rollout, Settings());
  ASSERT_EQ(outcome.status, world::ActionStatus::kMoved) << outcome.message;
  EXPECT_GE(outcome.goal_delta_q, 0.3);
  ASSERT_EQ(outcome.delta_q.size(), 1u);
  EXPECT_EQ(outcome.delta_q[0], outcome.goal_delta_q);
  ExpectEarlyDecisionMatchesFullRun(drawer, rollout, world::ActionStatus::kMoved, Settings());
}

TEST_P(SimulateAction, HookGraspMovesTheDoor) {
  const world::ArticulatedObject door = ShippedObject("door");
  const world::ActionRollout rollout =
      HookRollout(door, Eigen::Vector3d(0.95, -0.17, 0.4), Eigen::Vector3d::UnitZ());
  const world::ActionOutcome outcome =
      world::SimulateAction(door, world::SoftHandDescription{}, rollout, Settings());
  ASSERT_EQ(outcome.status, world::ActionStatus::kMoved) << outcome.message;
  EXPECT_GE(outcome.goal_delta_q, 0.5);
  ExpectEarlyDecisionMatchesFullRun(door, rollout, world::ActionStatus::kMoved, Settings());
}

TEST_P(SimulateAction, AGraspBesideTheHandleMissesAndIsDecidedWhenTheHandHasClosed) {
  // 30 cm to the side of the drawer, in the air.
  const world::ArticulatedObject drawer = ShippedObject("drawer");
  const world::ActionRollout rollout =
      HookRollout(drawer, Eigen::Vector3d(0.94, 0.55, 0.675), Eigen::Vector3d::UnitY());
  const world::ActionOutcome outcome =
      world::SimulateAction(drawer, world::SoftHandDescription{}, rollout, Settings());
  EXPECT_EQ(outcome.status, world::ActionStatus::kMissed) << outcome.message;
  EXPECT_TRUE(outcome.decided_early);
  EXPECT_NEAR(outcome.end_time, rollout.closed_time, Settings().report_interval + 1e-9);
  EXPECT_EQ(outcome.goal_delta_q, 0.0);
  ExpectEarlyDecisionMatchesFullRun(drawer, rollout, world::ActionStatus::kMissed, Settings());
}

TEST_P(SimulateAction, APushOnTheWrongSideOfTheDoorSlipsOffAndIsDecidedOnceAllIsAtRest) {
  const world::ArticulatedObject door = ShippedObject("door");
  Action action;
  action.X_WG.R.col(0) = Eigen::Vector3d::UnitZ();
  action.X_WG.R.col(2) = Eigen::Vector3d::UnitX();
  action.X_WG.R.col(1) = action.X_WG.R.col(2).cross(action.X_WG.R.col(0));
  action.X_WG.p = Eigen::Vector3d(0.98 - 0.002, -0.02, 0.4);
  action.approach_W = Eigen::Vector3d::UnitX();
  const world::ActionRollout rollout =
      PlanRollout(action, GroundTruthJointModel(door, 0), 0, ActionTiming{});
  const world::ActionOutcome outcome =
      world::SimulateAction(door, world::SoftHandDescription{}, rollout, Settings());
  EXPECT_EQ(outcome.status, world::ActionStatus::kSlippedOff) << outcome.message;
  EXPECT_TRUE(outcome.decided_early);
  EXPECT_LT(outcome.end_time, Settings().duration);
  EXPECT_LT(std::abs(outcome.goal_delta_q), 0.01);
  ExpectEarlyDecisionMatchesFullRun(door, rollout, world::ActionStatus::kSlippedOff, Settings());
}

TEST_P(SimulateAction, HeavyDrawerEdgeGraspSlipsOff) {
  const world::ArticulatedObject drawer = OpenTopDrawer(40.0, 20.0);
  const world::ActionRollout rollout =
      PlanRollout(EdgeGrasp(), GroundTruthJointModel(drawer, 0), 0, ActionTiming{});
  ExpectEarlyDecisionMatchesFullRun(drawer, rollout, world::ActionStatus::kSlippedOff, Settings());
}

TEST_P(SimulateAction, AHandThatStartsInsideTheObjectIsInfeasibleAndNotSimulated) {
  // The palm's face 1.5 cm deep in the drawer's front plate (x = 0.98 to 1.0).
  const world::ArticulatedObject drawer = ShippedObject("drawer");
  Action action = HookGrasp(Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY(),
                            Eigen::Vector3d::UnitX(), 0.01);
  action.X_WG.p.x() = 0.995;
  const world::ActionOutcome outcome = world::SimulateAction(
      drawer, world::SoftHandDescription{},
      PlanRollout(action, GroundTruthJointModel(drawer, 0), 0, ActionTiming{}), Settings());
  EXPECT_EQ(outcome.status, world::ActionStatus::kInfeasible);
  EXPECT_NE(outcome.message.find("inside the object"), std::string::npos) << outcome.message;
  EXPECT_EQ(outcome.steps, 0);
  EXPECT_EQ(outcome.goal_delta_q, 0.0);
  ASSERT_EQ(outcome.delta_q.size(), 1u);
}

TEST_P(SimulateAction, RejectsAGoalThatIsNotAMovableJoint) {
  const world::ArticulatedObject drawer = ShippedObject("drawer");
  world::ActionRollout rollout =
      HookRollout(drawer, Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY());
  rollout.goal_joint = 3;
  EXPECT_THROW(world::SimulateAction(drawer, world::SoftHandDescription{}, rollout, Settings()),
               std::invalid_argument);
}

TEST_P(SimulateAction, OutcomesAreTheSameOnOneAndTwoThreads) {
  const world::ArticulatedObject drawer = ShippedObject("drawer");
  std::vector<world::ActionRollout> rollouts;
  for (double y : {-0.05, 0.0, 0.55})
    rollouts.push_back(
        HookRollout(drawer, Eigen::Vector3d(0.94, y, 0.675), Eigen::Vector3d::UnitY()));
  const auto one =
      world::SimulateActions(drawer, world::SoftHandDescription{}, rollouts, Settings(), {}, 1);
  const auto two =
      world::SimulateActions(drawer, world::SoftHandDescription{}, rollouts, Settings(), {}, 2);
  ASSERT_EQ(one.size(), 3u);
  ASSERT_EQ(two.size(), 3u);
  for (size_t i = 0; i < one.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(one[i].status, two[i].status);
    EXPECT_EQ(one[i].goal_delta_q, two[i].goal_delta_q);  // Bit for bit.
    EXPECT_EQ(one[i].end_time, two[i].end_time);
    EXPECT_EQ(one[i].realizations, two[i].realizations);
  }
  EXPECT_EQ(one[2].status, world::ActionStatus::kMissed);
  EXPECT_EQ(one[1].status, world::ActionStatus::kMoved);
}

INSTANTIATE_TEST_SUITE_P(SelectorSimulators, SimulateAction,
                         ::testing::Values(world::IntegratorType::kCpodes,
                                           world::IntegratorType::kImplicitEuler),
                         IntegratorName);

// ---- Contact on meshes: the gap behind a handle is what a hook grasp needs.

// A drawer stiff enough that fingers pinching a solid block by friction cannot break it loose,
// while fingers hooked behind a bar can (measured: the block's pinch opens the drawer up to about
// 10 N of stiction and slips off from 15 N; the hook opens it at 45 N still).
constexpr double kHookOnlyStiction = 20.0;

/// The shipped drawer with its bar handle (the bar and its two posts, the link's cylinders)
/// replaced by `handle`, and with the given stiction.
world::ArticulatedObject DrawerWithHandle(const world::Shape& handle, double stiction) {
  world::ArticulatedObject drawer = ShippedObject("drawer");
  world::Link& link = drawer.links[drawer.FindLink("drawer")];
  std::erase_if(link.shapes, [](const world::Shape& shape) {
    return std::holds_alternative<world::Cylinder>(shape.geometry);
  });
  link.shapes.push_back(handle);
  drawer.joints[0].friction.stiction = stiction;
  drawer.joints[0].friction.kinetic = stiction / 2.0;
  return drawer;
}

/// scenarios/meshes/staple_handle.obj: the bar and its posts as one mesh, in the drawer's frame.
world::Shape StapleHandleMesh() {
  world::Mesh mesh;
  mesh.file = ipsim::testing::ScenarioDir() + "/meshes/staple_handle.obj";
  return world::Shape{mesh, common::Pose{}};
}

/// The same handle as the box that bounds it: no gap between the bar and the front.
world::Shape StapleHandleBoundingBox() {
  const world::Mesh mesh = std::get<world::Mesh>(StapleHandleMesh().geometry);
  const world::MeshBounds bounds = world::ReadMeshBounds(mesh.file, mesh.scale);
  return world::Shape{world::Box{bounds.max - bounds.min},
                      common::Pose{Eigen::Matrix3d::Identity(), (bounds.max + bounds.min) / 2.0}};
}

world::ActionOutcome HookTheStapleHandle(const world::ArticulatedObject& drawer,
                                         world::IntegratorType type) {
  const world::ActionRollout rollout =
      HookRollout(drawer, Eigen::Vector3d(0.94, 0.0, 0.675), Eigen::Vector3d::UnitY());
  return world::SimulateAction(drawer, world::SoftHandDescription{}, rollout,
                               SelectorSettings(type));
}

class MeshHandle : public ::testing::TestWithParam<world::IntegratorType> {};

TEST_P(MeshHandle, CapsuleFingersHookAMeshHandleAndOpenTheDrawer) {
  const world::ActionOutcome outcome =
      HookTheStapleHandle(DrawerWithHandle(StapleHandleMesh(), kHookOnlyStiction), GetParam());
  EXPECT_EQ(outcome.status, world::ActionStatus::kMoved) << outcome.message;
  EXPECT_GE(outcome.goal_delta_q, 0.2);
}

TEST_P(MeshHandle, TheSameHandleAsItsBoundingBoxCannotBeHooked) {
  const world::ActionOutcome outcome = HookTheStapleHandle(
      DrawerWithHandle(StapleHandleBoundingBox(), kHookOnlyStiction), GetParam());
  EXPECT_NE(outcome.status, world::ActionStatus::kMoved) << outcome.message;
  EXPECT_LT(outcome.goal_delta_q, 0.02);
}

INSTANTIATE_TEST_SUITE_P(SelectorSimulators, MeshHandle,
                         ::testing::Values(world::IntegratorType::kCpodes,
                                           world::IntegratorType::kImplicitEuler),
                         IntegratorName);

// ---- Friction that holds: a grasp loaded below the friction limit must not creep off.

/// What happened to a block held against gravity by the palm's friction.
struct FrictionHold {
  double normal_force = 0.0;  ///< The wrist's push on the block once settled (0.3 s), N.
  double slip = 0.0;          ///< How far the block slid down along the palm from 0.3 s to 1.5 s.
};

/// A block of `mass` that slides freely on a vertical prismatic joint, held up against gravity
/// only by the friction of the palm's face (its four spheres), which the wrist spring presses
/// 5 mm into the block's side. The block slides along the palm's x axis, across the fingers, and
/// is narrower than the palm along y, so that the fingers and the thumb touch nothing. The slip
/// is the block's descent less the palm's (the wrist spring gives under the load: no slip).
/// The block on its rail, and the command that presses the palm against it.
struct BlockHold {
  world::ArticulatedObject object;
  world::HandCommand command;
};

BlockHold BlockOnARail(double mass) {
  world::ArticulatedObject object;
  object.name = "block_on_a_rail";
  world::Link rail;
  rail.name = "rail";
  world::Link block;
  block.name = "block";
  block.shapes.push_back(
      world::Shape{world::Box{Eigen::Vector3d(0.1, 0.084, 0.4)},
                   common::Pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.05, 0.0, 0.0)}});
  block.inertial.mass = mass;
  block.inertial.p_LoLcm_L = Eigen::Vector3d(0.05, 0.0, 0.0);
  block.inertial.I_Lcm_L = Eigen::Matrix3d::Identity() * 0.001;
  object.links = {rail, block};
  world::Joint slide;
  slide.name = "z";
  slide.type = common::JointType::kPrismatic;
  slide.parent = "rail";
  slide.child = "block";
  slide.axis_J = Eigen::Vector3d::UnitZ();
  object.joints = {slide};
  // The block's face at x = 0 faces -x; the palm's face (z_H) looks at it along +x, its x axis
  // up along the rail, the fingers sideways. It starts 2 mm off and is pressed in within 0.1 s.
  world::HandCommand command;
  common::Pose X_WH;
  X_WH.R.col(0) = Eigen::Vector3d::UnitZ();
  X_WH.R.col(1) = -Eigen::Vector3d::UnitY();
  X_WH.R.col(2) = Eigen::Vector3d::UnitX();
  common::Pose pressed = X_WH;
  pressed.p.x() = 0.005;
  X_WH.p.x() = -0.002;
  command.times = {0.0, 0.1};
  command.X_WH = {X_WH, pressed};
  command.pressure.times = {0.0};
  command.pressure.values = {0.0};
  return {object, command};
}

/// The block held by the Simbody hand-object world (CPodes), or by the selector's stepper.
FrictionHold HoldABlockByFriction(const world::SoftHandDescription& hand, double mass,
                                  bool stepper = false) {
  const auto [object, command] = BlockOnARail(mass);
  if (stepper) {
    world::HandObjectStepper world(object, hand, command, Eigen::Vector3d(0.0, 0.0, -9.81), 1e-3);
    const auto slip = [&] { return world.JointQ(0) - world.PalmPose().p.z(); };
    EXPECT_EQ(world.AdvanceTo(0.3), "");
    // At rest, the wrist spring's stretch is the push on the block.
    const double normal_force =
        hand.drive_stiffness * (command.X_WH.back().p.x() - world.PalmPose().p.x());
    const double settled = slip();
    EXPECT_EQ(world.AdvanceTo(1.5), "");
    return {normal_force, settled - slip()};
  }
  world::SimulationSettings settings = HandSettings(1.5);
  settings.report_interval = 0.05;
  const world::HandSimulationResult result =
      world::SimulateHandOnObject(object, hand, command, settings);
  EXPECT_EQ(result.status, world::SimulationStatus::kOk) << result.message;
  const int q = result.series.FindColumn("q_z");
  const int palm = result.series.FindColumn("palm_z");
  const auto row_at = [&](double t) -> const std::vector<double>& {
    for (const auto& row : result.series.rows)
      if (row[0] >= t - 1e-9) return row;
    return result.series.rows.back();
  };
  const std::vector<double>& settled = row_at(0.3);
  const auto slip = [&](const std::vector<double>& row) { return row[q] - row[palm]; };
  return {settled[result.series.FindColumn("wrench_fx")], slip(settled) - slip(row_at(1.5))};
}

/// The slip of a block whose weight is `load_fraction` of mu times the normal force, as measured
/// on a block too light to matter.
double SlipAtLoad(const world::SoftHandDescription& hand, double load_fraction,
                  bool stepper = false) {
  const double normal_force = HoldABlockByFriction(hand, 1e-3, stepper).normal_force;
  EXPECT_GT(normal_force, 5.0);
  const double mass = load_fraction * hand.contact_friction * normal_force / 9.81;
  const FrictionHold hold = HoldABlockByFriction(hand, mass, stepper);
  if (load_fraction < 1.0) {
    EXPECT_NEAR(hold.normal_force, normal_force, 0.05 * normal_force) << "the same grasp";
  }
  return hold.slip;
}

TEST(ContactFriction, AGraspLoadedAtHalfTheFrictionLimitCreepsAtMostTwoMillimetresIn1200Ms) {
  const double creep = SlipAtLoad(world::SoftHandDescription{}, 0.5);
  std::cout << "creep at 50 % of mu N over 1.2 s: " << creep * 1000.0 << " mm\n";
  EXPECT_LE(std::abs(creep), 0.002);
}

TEST(ContactFriction, OnTheSelectorsStepperAGraspAtHalfTheLimitCreepsAtMostTwoMillimetres) {
  const double creep = SlipAtLoad(world::SoftHandDescription{}, 0.5, /*stepper=*/true);
  std::cout << "stepper: creep at 50 % of mu N over 1.2 s: " << creep * 1000.0 << " mm\n";
  EXPECT_LE(std::abs(creep), 0.002);
}

TEST(ContactFriction, OnTheSelectorsStepperAGraspAboveTheLimitSlides) {
  EXPECT_GT(SlipAtLoad(world::SoftHandDescription{}, 1.5, /*stepper=*/true), 1.0);
}

TEST(ContactFriction, AGraspLoadedAboveTheFrictionLimitSlides) {
  // The same block at 1.5 mu N: the palm cannot hold it (it falls 7 m in the 1.2 s), so it is the
  // palm's friction, nothing else, that holds the block in the test above.
  EXPECT_GT(SlipAtLoad(world::SoftHandDescription{}, 1.5), 1.0);
}

}  // namespace
}  // namespace ipsim::robot
