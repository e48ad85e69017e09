// Scenario files: the shipped ones load with their defaults, and a resolved scenario reloads to
// the same run.

#include <gtest/gtest.h>

#include "app/run.h"
#include "app/scenario.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

using ipsim::testing::ReadFile;
using ipsim::testing::ScenarioDir;
using ipsim::testing::ScratchDir;
using ipsim::testing::WriteFile;

TEST(Scenario, DrawerLoadsWithDefaults) {
  const Scenario scenario = LoadScenario(ScenarioDir() + "/drawer.yaml");
  EXPECT_EQ(scenario.name, "drawer");
  EXPECT_EQ(scenario.seed, 1u);
  ASSERT_EQ(scenario.object.joints.size(), 1u);
  const world::Joint& slide = scenario.object.joints[0];
  EXPECT_EQ(slide.type, common::JointType::kPrismatic);
  EXPECT_DOUBLE_EQ(slide.friction.stiction, 2.9);
  EXPECT_DOUBLE_EQ(slide.friction.kinetic, 1.0);
  EXPECT_TRUE(slide.axis_J.isApprox(Eigen::Vector3d(-1, 0, 0)));
  // The drawer's inertia is not given: it comes from its shapes, so its centre of mass lies
  // inside the drawer box behind the front.
  const world::Link& drawer = scenario.object.links[scenario.object.FindLink("drawer")];
  EXPECT_GT(drawer.inertial.p_LoLcm_L.x(), 0.05);
  EXPECT_EQ(scenario.interactions.size(), 1u);
  EXPECT_EQ(scenario.simulation.integrator.type, world::IntegratorType::kRungeKuttaMerson);
  EXPECT_DOUBLE_EQ(scenario.golden.tolerance.rtol, 1e-6);
  EXPECT_EQ(scenario.golden.dir, std::string(IPSIM_SOURCE_ROOT) + "/golden/drawer");
}

TEST(Scenario, UrdfCabinetTakesFrictionByJointName) {
  const Scenario scenario = LoadScenario(ScenarioDir() + "/cabinet.yaml");
  ASSERT_EQ(scenario.object.joints.size(), 2u);
  const world::Joint& hinge = scenario.object.joints[scenario.object.FindJoint("door_hinge")];
  EXPECT_DOUBLE_EQ(hinge.friction.stiction, 0.4);
  EXPECT_DOUBLE_EQ(hinge.friction.kinetic, 0.15);
  EXPECT_DOUBLE_EQ(hinge.friction.damping, 0.05);
  EXPECT_TRUE(scenario.object.X_WR.p.isApprox(Eigen::Vector3d(1, 0, 0)));
  // Defaults of keys the file leaves out.
  EXPECT_DOUBLE_EQ(scenario.simulation.integrator.accuracy, 1e-6);
  EXPECT_TRUE(scenario.simulation.gravity_W.isApprox(Eigen::Vector3d(0, 0, -9.81)));
}

TEST(Scenario, DegreesAreConvertedToRadians) {
  const Scenario scenario = LoadScenario(ScenarioDir() + "/drawer.yaml");
  const world::Link& drawer = scenario.object.links[scenario.object.FindLink("drawer")];
  // The bar handle is a cylinder rolled by 90 degrees: its axis (z) lies along -y.
  const world::Shape& bar = drawer.shapes.at(5);
  ASSERT_TRUE(std::holds_alternative<world::Cylinder>(bar.geometry));
  EXPECT_TRUE((bar.X_LG.R * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(Scenario, ResolvedScenarioReloadsToTheSameRun) {
  for (const char* name : {"drawer", "door", "cabinet", "drawer_grasp"}) {
    SCOPED_TRACE(name);
    const auto dir = ScratchDir(std::string("resolved_") + name);
    const Scenario original = LoadScenario(ScenarioDir() + "/" + name + ".yaml");
    const RunOutcome first = RunScenario(original, (dir / "first").string());
    const std::string resolved_file = (dir / "first" / "scenario.resolved.yaml").string();
    const Scenario reloaded = LoadScenario(resolved_file);
    // Resolving is idempotent apart from the comment naming the source file.
    const std::string again = ToResolvedYaml(reloaded);
    const std::string before = ReadFile(resolved_file);
    EXPECT_EQ(again.substr(again.find('\n')), before.substr(before.find('\n')));
    const RunOutcome second = RunScenario(reloaded, (dir / "second").string());
    EXPECT_EQ(ReadFile(dir / "first" / "timeseries.csv"),
              ReadFile(dir / "second" / "timeseries.csv"));
    EXPECT_EQ(ReadFile(dir / "first" / "summary.json"), ReadFile(dir / "second" / "summary.json"));
  }
}

TEST(Scenario, EncoderModelIsOffByDefaultAndResolvesWhenOn) {
  const std::string file = ScenarioDir() + "/drawer_grasp.yaml";
  const Scenario plain = LoadScenario(file);
  EXPECT_FALSE(plain.robot_action->robot.encoders.has_value());
  EXPECT_NE(ToResolvedYaml(plain).find("encoders: ~"), std::string::npos);

  std::string text = ReadFile(file);
  const std::string key = "    hand_mount:";
  ASSERT_NE(text.find(key), std::string::npos);
  text.insert(text.find(key), "    encoders: {}\n");
  const Scenario encoded = ParseScenario(text, file);
  ASSERT_TRUE(encoded.robot_action->robot.encoders.has_value());
  EXPECT_EQ(encoded.robot_action->robot.encoders->counts_per_revolution,
            sensors::WamJointCountsPerRevolution());
  const std::string resolved = ToResolvedYaml(encoded);
  EXPECT_NE(resolved.find("counts_per_revolution:"), std::string::npos);
  EXPECT_TRUE(ParseScenario(resolved, file).robot_action->robot.encoders.has_value());
}

TEST(Scenario, SpringInteractionAndIntegratorKeysParse) {
  const auto dir = ScratchDir("parse_keys");
  const std::string text = R"(
name: tiny
world:
  object:
    links:
      - {name: base, mass: 1.0}
      - {name: slider, mass: 0.5, com: [0, 0, 0], inertia: {ixx: 0.01, iyy: 0.01, izz: 0.01}}
    joints:
      - {name: x, type: prismatic, parent: base, child: slider, axis: [2, 0, 0],
         limits: {lower: -1, upper: 1}, q0: 0.2}
interaction:
  - {type: spring, link: slider, stiffness: 100, path: {times: [0, 1], points: [[0.2, 0, 0], [0.5, 0, 0]]}}
simulation: {duration: 0.5, gravity: [0, 0, 0], report_interval: 0.1,
             integrator: {type: cpodes, accuracy: 1.0e-5}}
outputs: {report: false}
golden: {dir: elsewhere, atol: 0.001}
)";
  WriteFile(dir / "tiny.yaml", text);
  const Scenario scenario = LoadScenario((dir / "tiny.yaml").string());
  EXPECT_TRUE(scenario.object.joints[0].axis_J.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_DOUBLE_EQ(scenario.object.joints[0].q0, 0.2);
  EXPECT_EQ(scenario.simulation.integrator.type, world::IntegratorType::kCpodes);
  EXPECT_EQ(scenario.golden.dir, (dir / "elsewhere").string());
  EXPECT_DOUBLE_EQ(scenario.golden.tolerance.atol, 0.001);
  const auto& spring = std::get<world::PulledSpring>(scenario.interactions.at(0));
  EXPECT_DOUBLE_EQ(spring.stiffness, 100.0);
  const RunOutcome outcome = RunScenario(scenario, (dir / "run").string());
  EXPECT_EQ(outcome.result.status, world::SimulationStatus::kOk);
  // Frictionless: the slider follows the spring's anchor outwards.
  EXPECT_GT(outcome.result.joints[0].final_q, 0.21);
  EXPECT_EQ(outcome.result.series.rows.size(), 6u);
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "timeseries.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "run" / "report.html"));
}

TEST(Scenario, SettingsChangeWhatTheyNameAndNothingElse) {
  const Scenario scenario = LoadScenario(ScenarioDir() + "/drawer_estimate.yaml");
  const Scenario changed =
      WithSettings(scenario, {"estimator.features.motion_features=300", "seed=7",
                              "estimator.bodies.min_features_new_body=6"});
  EXPECT_EQ(changed.estimator.features.motion_features, 300);
  EXPECT_EQ(changed.estimator.bodies.min_features_new_body, 6);
  EXPECT_EQ(changed.seed, 7u);
  Scenario expected = changed;
  expected.estimator = scenario.estimator;
  expected.seed = scenario.seed;
  EXPECT_EQ(ToResolvedYaml(expected), ToResolvedYaml(scenario));
  EXPECT_EQ(ToResolvedYaml(WithSettings(scenario, {})), ToResolvedYaml(scenario));
}

TEST(Scenario, ABadSettingIsAScenarioErrorNamingIt) {
  const Scenario scenario = LoadScenario(ScenarioDir() + "/drawer_estimate.yaml");
  for (const std::string& bad : {std::string("estimator.features.motion_features"),  // No value.
                                 std::string("estimator.features.no_such_option=1"),
                                 std::string("estimator.features.motion_features=-3"),
                                 std::string("estimator.features.motion_features=[1, 2"),
                                 std::string("nothing.here.at_all=1")}) {
    try {
      WithSettings(scenario, {bad});
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("--set"), std::string::npos) << e.what();
    }
  }
}

TEST(Scenario, ASelectSectionLoadsResolvesAndReloads) {
  const std::string file = ScenarioDir() + "/drawer_select.yaml";
  const Scenario scenario = LoadScenario(file);
  ASSERT_TRUE(scenario.select.has_value());
  EXPECT_EQ(scenario.select->sampler, selector::SamplerKind::kBayesianOptimization);
  EXPECT_EQ(scenario.select->models, 2);
  EXPECT_EQ(scenario.select->batches, 3);
  EXPECT_EQ(scenario.select->batch_size, 80);
  EXPECT_TRUE(scenario.select->from_first_observation);
  EXPECT_TRUE(scenario.select->execute);
  EXPECT_FALSE(scenario.select->stiction.has_value());
  const Scenario reloaded = ParseScenario(ToResolvedYaml(scenario), file);
  ASSERT_TRUE(reloaded.select.has_value());
  EXPECT_EQ(ToResolvedYaml(reloaded), ToResolvedYaml(scenario));
  // Without the section, run only runs the demonstration.
  EXPECT_FALSE(LoadScenario(ScenarioDir() + "/drawer_estimate.yaml").select.has_value());
}

TEST(Scenario, ASelectSectionStatesFrictionAndRefusesWhatCannotBeDone) {
  const std::string file = ScenarioDir() + "/drawer_select.yaml";
  const std::string text = ReadFile(file);
  const Scenario stated = ParseScenario(
      text + "  stiction: {mean: 6.0, std: 0.2}\n  kinetic: {mean: 2.0, std: 0.1}\n", file);
  ASSERT_TRUE(stated.select->stiction.has_value());
  EXPECT_EQ(stated.select->stiction->mean, 6.0);
  EXPECT_EQ(stated.select->kinetic->std, 0.1);
  const auto refused = [&](const std::string& changed, const std::string& key) {
    try {
      ParseScenario(changed, file);
    } catch (const ScenarioError& e) {
      EXPECT_NE(e.key_path().find(key), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  EXPECT_TRUE(refused(text + "  samples: 3\n", "select"));
  EXPECT_TRUE(refused(text + "  stiction: {mean: -1.0, std: 0.2}\n", "select.stiction.mean"));
  std::string unknown_sampler = text;
  unknown_sampler.replace(unknown_sampler.find("sampler: bo"), 11, "sampler: grid");
  EXPECT_TRUE(refused(unknown_sampler, "select.sampler"));
  std::string execute_from_the_end = text;
  execute_from_the_end.replace(execute_from_the_end.find("from_first_observation: true"), 28,
                               "from_first_observation: false");
  EXPECT_TRUE(refused(execute_from_the_end, "select.execute"));
  // Selecting needs a robot's demonstration to estimate from.
  const std::string drawer = ReadFile(ScenarioDir() + "/drawer.yaml");
  EXPECT_TRUE(refused(drawer + "select: {}\n", "select"));
}

}  // namespace
}  // namespace ipsim::app
