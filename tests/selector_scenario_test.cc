// Algorithm 1 on the belief the shipped drawer demonstration gives: it finds actions that close
// the drawer in every sampled model, the arm reaches them, and threads do not change the result.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/estimate.h"
#include "app/run.h"
#include "app/scenario.h"
#include "app/select.h"
#include "selector/selector.h"

namespace ipsim::app {
namespace {

class DrawerSelection : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new Scenario(LoadScenario(ShippedScenarioDir() + "/drawer_estimate.yaml"));
    estimate_ = new EstimateResult(EstimateFromScenario(*scenario_, EstimateOptions{}));
  }
  static void TearDownTestSuite() {
    delete estimate_;
    delete scenario_;
  }
  static selector::ArmReach Reach() { return ScenarioReach(*scenario_); }
  static selector::SelectorOptions Small(int threads) {
    selector::SelectorOptions options;
    options.batches = 3;
    options.batch_size = 60;
    options.threads = threads;
    options.sampler = selector::SamplerKind::kEvolutionStrategy;
    return options;
  }
  static Scenario* scenario_;
  static EstimateResult* estimate_;
};
Scenario* DrawerSelection::scenario_ = nullptr;
EstimateResult* DrawerSelection::estimate_ = nullptr;

TEST_F(DrawerSelection, FindsAReachableActionThatClosesTheDrawerInEveryModel) {
  const selector::Selection selection = selector::SelectAction(
      estimate_->belief, Reach(), scenario_->robot_action->robot.hand, Small(2), 17);
  ASSERT_EQ(selection.message, "");
  ASSERT_GE(selection.best, 0);
  const selector::EvaluatedAction& best = selection.actions[selection.best];
  EXPECT_NE(best.feasibility, selector::Feasibility::kDropped);
  // The believed range is the 0.35 m the demonstration opened; a* closes most of it in every
  // model.
  const double range = std::abs(robot::MoveTarget(selection.joint) - selection.joint.q);
  EXPECT_GT(range, 0.3);
  for (double dq : best.delta_q) EXPECT_GT(dq, 0.8 * range);
  int counted = 0;
  for (const selector::BatchSummary& b : selection.batches)
    counted += b.feasible + b.repaired + b.dropped;
  EXPECT_EQ(counted, static_cast<int>(selection.actions.size()));
  // Dropped actions are never simulated.
  for (const selector::EvaluatedAction& a : selection.actions) {
    if (a.feasibility != selector::Feasibility::kDropped) continue;
    for (const auto& outcome : a.outcomes) EXPECT_FALSE(outcome.has_value());
  }
}

TEST_F(DrawerSelection, OneAndTwoThreadsGiveTheSameSelection) {
  const auto one = selector::SelectAction(estimate_->belief, Reach(),
                                          scenario_->robot_action->robot.hand, Small(1), 23);
  const auto two = selector::SelectAction(estimate_->belief, Reach(),
                                          scenario_->robot_action->robot.hand, Small(2), 23);
  ASSERT_EQ(one.actions.size(), two.actions.size());
  EXPECT_EQ(one.best, two.best);
  for (size_t i = 0; i < one.actions.size(); ++i) {
    EXPECT_EQ(one.actions[i].x, two.actions[i].x) << i;
    EXPECT_EQ(one.actions[i].feasibility, two.actions[i].feasibility) << i;
    EXPECT_EQ(one.actions[i].delta_q, two.actions[i].delta_q) << i;
  }
}

TEST_F(DrawerSelection, TheSelectedActionIsExecutedByTheWholeRobotFromTheScenariosStart) {
  selector::SelectorOptions options = Small(2);
  options.from_first_observation = true;
  // Few uniform draws meet the bar from its first observation; the GP finds it from them.
  options.sampler = selector::SamplerKind::kBayesianOptimization;
  options.batch_size = 100;
  const SelectResult result = SelectOnEstimate(*scenario_, *estimate_, options, 5, nullptr);
  ASSERT_GE(result.selection.best, 0) << result.selection.message;
  // From the first observation the drawer starts closed and the move opens it.
  EXPECT_NEAR(result.selection.joint.q, 0.0, 1e-12);
  EXPECT_GT(robot::MoveTarget(result.selection.joint), 0.3);
  const std::optional<SelectedExecution> execution = ExecuteSelected(*scenario_, result);
  ASSERT_TRUE(execution.has_value());
  EXPECT_EQ(execution->status, "ok") << execution->message;
  // The drawer's true axis points the believed way: the achieved motion is q_end - q_start.
  EXPECT_DOUBLE_EQ(execution->achieved_delta_q, execution->q_end - execution->q_start);
  EXPECT_EQ(execution->q_start, 0.0);
  EXPECT_EQ(execution->predicted_delta_q,
            result.selection.actions[result.selection.best].expected_delta_q);
  EXPECT_FALSE(execution->true_model_status.empty());
  EXPECT_FALSE(execution->true_model_with_reach_status.empty());
  ASSERT_FALSE(execution->series.rows.empty());
  EXPECT_EQ(execution->series.rows.front().size(), execution->series.columns.size());
  EXPECT_GE(execution->series.FindColumn("q_drawer_slide"), 0);
}

TEST_F(DrawerSelection, WritesTheSelectionItsActionsAndAReportWithAStarMarked) {
  const SelectResult result = SelectOnEstimate(*scenario_, *estimate_, Small(2), 5, nullptr);
  ASSERT_GE(result.selection.best, 0) << result.selection.message;
  const std::string dir = ::testing::TempDir() + "/ipsim_select_outputs";
  WriteSelection(result, dir);
  for (const char* file :
       {"selection.json", "actions.csv", "report.html", "best_on_camera.png", "best_on_meshes.png"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / file)) << file;
  // One row per evaluated action, and the JSON names the same a*.
  std::ifstream csv(std::filesystem::path(dir) / "actions.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + static_cast<int>(result.selection.actions.size()));
  std::ifstream json_file(std::filesystem::path(dir) / "selection.json");
  const nlohmann::json json = nlohmann::json::parse(json_file);
  EXPECT_EQ(json["best"]["index"].get<int>(), result.selection.best);
  EXPECT_EQ(json["grasp_type"].get<std::string>(), result.grasp_types[result.selection.best]);
  EXPECT_EQ(json["batches"].size(), result.selection.batches.size());
}

TEST_F(DrawerSelection, AnActionOnThePartWhereTheDemonstrationLeftItIsNotExecuted) {
  const SelectResult result = SelectOnEstimate(*scenario_, *estimate_, Small(2), 5, nullptr);
  ASSERT_GE(result.selection.best, 0) << result.selection.message;
  const std::optional<SelectedExecution> execution = ExecuteSelected(*scenario_, result);
  ASSERT_TRUE(execution.has_value());
  EXPECT_EQ(execution->status, "not_executed");
  EXPECT_TRUE(execution->series.rows.empty());
}

/// A contact of the hand with shape `shape` of link `link` at p_W.
world::HandObjectContact TouchAt(int link, int shape, const Eigen::Vector3d& p_W) {
  world::HandObjectContact contact;
  contact.hand_body = 1;
  contact.object_link = link;
  contact.object_shape = shape;
  contact.contact.p_W = p_W;
  return contact;
}

TEST(GraspType, NamesTheMostSpecificThingTheHandTouches) {
  const Scenario scenario = LoadScenario(ShippedScenarioDir() + "/drawer_estimate.yaml");
  const std::vector<common::Pose> X_WL = world::LinkPosesAtRest(scenario.object);
  // Link 1 is the drawer: shape 0 its front, whose face at x = 0.98 spans y in [-0.23, 0.23]
  // and z in [0.58, 0.77]; shape 5 its bar. Link 0 is the cabinet.
  const auto face = TouchAt(1, 0, {0.98, 0.1, 0.64});
  const auto top_edge = TouchAt(1, 0, {0.98, -0.1, 0.765});
  const auto bar = TouchAt(1, 5, {0.93, 0.0, 0.675});
  const auto cabinet = TouchAt(0, 2, {1.0, 0.0, 0.78});
  EXPECT_EQ(GraspType(scenario.object, X_WL, {face}), "surface");
  EXPECT_EQ(GraspType(scenario.object, X_WL, {top_edge}), "edge");
  EXPECT_EQ(GraspType(scenario.object, X_WL, {face, bar, cabinet}), "handle");
  EXPECT_EQ(GraspType(scenario.object, X_WL, {face, top_edge, cabinet}), "edge");
  EXPECT_EQ(GraspType(scenario.object, X_WL, {cabinet}), "environment");
  EXPECT_EQ(GraspType(scenario.object, X_WL, {}), "none");
  // Indices that name nothing are not counted.
  EXPECT_EQ(
      GraspType(scenario.object, X_WL,
                {TouchAt(7, 0, Eigen::Vector3d::Zero()), TouchAt(1, 40, Eigen::Vector3d::Zero())}),
      "none");
}

TEST(GraspTypes, AHookOnTheBarHoldsTheHandleAndOneInTheAirNothing) {
  const Scenario scenario = LoadScenario(ShippedScenarioDir() + "/drawer_estimate.yaml");
  selector::Selection selection;
  selection.joint = robot::GroundTruthJointModel(scenario.object, 0);
  selector::EvaluatedAction on_bar, in_the_air;
  // The bar at q = 0 is centred at (0.94, 0, 0.675) along y; the front faces -x.
  on_bar.action = robot::HookGrasp({0.94, 0.0, 0.675}, Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitX(), 0.01);
  in_the_air.action =
      robot::HookGrasp({0.6, 0.0, 0.675}, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), 0.01);
  selection.actions = {on_bar, in_the_air};
  const selector::SelectorOptions options;
  const std::vector<std::string> types =
      GraspTypes(scenario.object, scenario.robot_action->robot.hand, selection, options.timing,
                 options.simulation, 2);
  EXPECT_EQ(types, (std::vector<std::string>{"handle", "none"}));
}

}  // namespace
}  // namespace ipsim::app
