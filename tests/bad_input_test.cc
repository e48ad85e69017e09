// Bad scenario input gives a clear error naming file:line:column and the key path, exit status 2
// and no run directory; a diverging simulation is recorded, not a crash.

#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/run.h"
#include "app/scenario.h"
#include "sensors/interaction_log.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

namespace fs = std::filesystem;
using ipsim::testing::IpsimBinary;
using ipsim::testing::ReadFile;
using ipsim::testing::RunCommand;
using ipsim::testing::ScenarioDir;
using ipsim::testing::ScratchDir;
using ipsim::testing::WriteFile;

// Line numbers below refer to this text (line 1 is "name: slide").
constexpr const char* kValid = R"(name: slide
world:
  object:
    links:
      - name: base
        mass: 1.0
      - name: slider
        mass: 2.0
        shapes:
          - {box: {size: [0.1, 0.1, 0.1]}}
    joints:
      - name: x
        type: prismatic
        parent: base
        child: slider
        axis: [1, 0, 0]
        limits: {lower: 0.0, upper: 0.4}
        friction: {stiction: 2.0, kinetic: 1.0}
interaction:
  - type: force
    link: slider
    direction: [1, 0, 0]
    profile: {times: [0, 1], values: [0, 5]}
simulation: {duration: 0.5}
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

struct BadCase {
  const char* name;
  std::string text;
  int line;                  // Expected 1-based line.
  std::string key_path;      // Expected key path.
  std::string message_part;  // Expected part of the message.
};

std::vector<BadCase> BadCases() {
  const std::string mesh_dir = ScenarioDir() + "/meshes";
  return {
      {"malformed_yaml", Replace(kValid, "axis: [1, 0, 0]", "axis: [1, 0, 0"), 17, "",
       "malformed YAML"},
      {"unknown_key",
       Replace(kValid, "        mass: 2.0\n", "        mass: 2.0\n        colour: red\n"), 9,
       "world.object.links[1].colour", "unknown key"},
      {"unknown_top_level_key", std::string(kValid) + "outputs_dir: /tmp\n", 25, "outputs_dir",
       "unknown key"},
      {"wrong_type", Replace(kValid, "mass: 2.0", "mass: heavy"), 8, "world.object.links[1].mass",
       "expected a finite number, got 'heavy'"},
      {"wrong_type_sequence", Replace(kValid, "axis: [1, 0, 0]", "axis: up"), 16,
       "world.object.joints[0].axis", "expected a sequence"},
      {"missing_urdf", "name: u\nworld:\n  object:\n    urdf: absent.urdf\n", 4,
       "world.object.urdf", "does not exist"},
      {"missing_mesh",
       Replace(kValid, "{box: {size: [0.1, 0.1, 0.1]}}", "{mesh: {file: meshes/absent.obj}}"), 10,
       "world.object.links[1].shapes[0].mesh.file", "does not exist"},
      {"negative_mass", Replace(kValid, "mass: 2.0", "mass: -2.0"), 8, "world.object.links[1].mass",
       "must be positive (-2)"},
      {"inverted_limits", Replace(kValid, "{lower: 0.0, upper: 0.4}", "{lower: 0.4, upper: 0.1}"),
       17, "world.object.joints[0].limits", "lower (0.4) above upper (0.1)"},
      {"unknown_joint_in_friction",
       Replace(kValid, "    joints:\n",
               "    friction:\n      hinge: {kinetic: 1.0}\n    joints:\n"),
       12, "world.object.friction.hinge", "unknown joint 'hinge'"},
      {"stiction_below_kinetic", Replace(kValid, "stiction: 2.0", "stiction: 0.5"), 18,
       "world.object.joints[0].friction", "stiction (0.5) below kinetic (1)"},
      {"unknown_link_in_interaction", Replace(kValid, "    link: slider", "    link: lid"), 21,
       "interaction[0].link", "unknown link 'lid'"},
      {"unknown_parent", Replace(kValid, "parent: base", "parent: wall"), 14,
       "world.object.joints[0].parent", "unknown link 'wall'"},
      {"times_not_increasing", Replace(kValid, "times: [0, 1]", "times: [1, 0]"), 23,
       "interaction[0].profile.times[1]", "strictly increase"},
      {"missing_required_key", Replace(kValid, "    link: slider\n", ""), 20, "interaction[0]",
       "missing required key 'link'"},
      {"unknown_integrator", Replace(kValid, "{duration: 0.5}", "{integrator: {type: euler}}"), 24,
       "simulation.integrator.type", "unknown integrator 'euler'"},
  };
}

// Test names show the case, not the bytes of the struct.
void PrintTo(const BadCase& bad, std::ostream* out) { *out << bad.name; }

class BadScenario : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScenario, NamesFileLineColumnAndKey) {
  const BadCase& bad = GetParam();
  const fs::path dir = ScratchDir(std::string("bad_") + bad.name);
  // The scenario sits next to scenarios/ so that relative mesh paths resolve against it.
  const fs::path file = dir / "bad.yaml";
  WriteFile(file, bad.text);
  try {
    LoadScenario(file.string());
    FAIL() << "no error for " << bad.name;
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), bad.line) << what;
    EXPECT_GT(e.column(), 0) << what;
    EXPECT_EQ(e.key_path(), bad.key_path) << what;
    EXPECT_NE(e.message().find(bad.message_part), std::string::npos) << what;
    EXPECT_EQ(what.rfind(file.string() + ":" + std::to_string(e.line()) + ":", 0), 0u) << what;
  }

  // The command line: exit status 2, the message on stderr, no run directory.
  const fs::path out = dir / "run";
  const fs::path err = dir / "stderr.txt";
  const int status = RunCommand(IpsimBinary() + " run " + file.string() + " --out " + out.string() +
                                " 2> " + err.string());
  EXPECT_EQ(status, 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(ReadFile(err).find(file.string() + ":"), std::string::npos) << ReadFile(err);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".run.partial"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, BadScenario, ::testing::ValuesIn(BadCases()),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(BadScenarioFile, MissingScenarioFile) {
  const fs::path dir = ScratchDir("missing_scenario");
  EXPECT_THROW(LoadScenario((dir / "absent.yaml").string()), ScenarioError);
  EXPECT_EQ(RunCommand(IpsimBinary() + " run " + (dir / "absent.yaml").string() + " --out " +
                       (dir / "run").string() + " 2> /dev/null"),
            2);
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(BadEstimateInput, MissingOrCorruptLogIsBadInputWithNoOutput) {
  const fs::path dir = ScratchDir("bad_estimate_input");
  WriteFile(dir / "garbage.log", "not an interaction log");
  for (const char* input : {"absent.log", "garbage.log"}) {
    SCOPED_TRACE(input);
    EXPECT_EQ(RunCommand(IpsimBinary() + " estimate " + (dir / input).string() + " --out " +
                         (dir / "estimate").string() + " 2> /dev/null"),
              2);
    EXPECT_FALSE(fs::exists(dir / "estimate"));
  }
  // --robot names a scenario without a robot: bad input.
  EXPECT_EQ(RunCommand(IpsimBinary() + " estimate " + (dir / "garbage.log").string() + " --robot " +
                       ipsim::testing::ScenarioDir() + "/drawer.yaml --out " +
                       (dir / "estimate").string() + " 2> /dev/null"),
            2);
  // A mechanism scenario has no camera to estimate from: bad input too.
  EXPECT_EQ(RunCommand(IpsimBinary() + " estimate " + ipsim::testing::ScenarioDir() +
                       "/drawer.yaml --out " + (dir / "estimate").string() + " 2> /dev/null"),
            2);
  EXPECT_FALSE(fs::exists(dir / "estimate"));
}

TEST(BadSelectInput, IsBadInputWithNoOutput) {
  // Each refused before anything is estimated or selected: status 2, nothing written.
  const fs::path dir = ScratchDir("bad_select_input");
  const std::string scenario = ipsim::testing::ScenarioDir() + "/drawer_estimate.yaml";
  const std::string out = " --out " + (dir / "select").string() + " 2> /dev/null";
  for (const std::string& arguments :
       {(dir / "absent.yaml").string(), dir.string(), scenario + " --sampler cma",
        scenario + " --stiction 3:x", scenario + " --kinetic -1:0.1",
        scenario + " --stiction nan:1", ipsim::testing::ScenarioDir() + "/drawer.yaml"}) {
    SCOPED_TRACE(arguments);
    EXPECT_EQ(RunCommand(IpsimBinary() + " select " + arguments + out), 2);
    EXPECT_FALSE(fs::exists(dir / "select"));
  }
}

/// Writes a log of `frames` uniform grey 3 x 2 RGB-D frames, 0.1 s apart, from an arm of
/// `num_arm_joints` joints.
void WriteGreyLog(const fs::path& path, int num_arm_joints, int frames) {
  sensors::LogHeader header;
  header.num_arm_joints = num_arm_joints;
  header.camera.intrinsics = {3, 2, 100.0, 100.0, 1.0, 0.5, 0.1, 10.0};
  sensors::LogWriter writer(path, header);
  for (int i = 0; i < frames; ++i) {
    common::RgbdFrame frame;
    frame.time = 0.1 * i;
    frame.width = 3;
    frame.height = 2;
    frame.rgb.assign(18, 128);
    frame.depth_m.assign(6, 1.0f);
    writer.Append(frame);
  }
  writer.Close();
}

// A log whose header its records contradict (here: a header that says 4 x 2 pixels, with a valid
// CRC, over frames of 3 x 2) is bad input, as a log with a corrupt header is: exit status 2, a
// message naming the byte offset of the first record the header made unreadable, no output.
TEST(BadEstimateInput, LogWithDamagedHeaderIsBadInputWithNoOutput) {
  const fs::path dir = ScratchDir("bad_estimate_header");
  const fs::path log = dir / "damaged_header.log";
  WriteGreyLog(log, /*num_arm_joints=*/7, /*frames=*/3);
  std::string bytes = ReadFile(log);
  // The header record's chunk starts at byte 12 (docs/log-format.md): type, length, payload
  // (num_arm_joints, then the width at payload byte 4), CRC-32 of type, length and payload.
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(std::uint8_t(bytes[at + i])) << (8 * i);
    return v;
  };
  const auto put_u32 = [&](std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>(v >> (8 * i));
  };
  const std::uint32_t length = u32(16);
  ASSERT_EQ(u32(24), 3u);
  put_u32(24, 4);
  put_u32(20 + length, sensors::Crc32({reinterpret_cast<const std::uint8_t*>(&bytes[12]),
                                       8 + std::size_t{length}}));
  WriteFile(log, bytes);

  const fs::path err = dir / "stderr.txt";
  EXPECT_EQ(RunCommand(IpsimBinary() + " estimate " + log.string() + " --out " +
                       (dir / "estimate").string() + " 2> " + err.string()),
            2);
  const std::string message = ReadFile(err);
  EXPECT_NE(message.find(log.string() + ": byte offset " + std::to_string(12 + 12 + length)),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("the header's intrinsics say 4x2"), std::string::npos) << message;
  EXPECT_EQ(message.find("no camera"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir / "estimate"));

  // A flipped bit in the header (its CRC no longer matches) is bad input too.
  bytes[24] = 5;
  WriteFile(log, bytes);
  EXPECT_EQ(RunCommand(IpsimBinary() + " estimate " + log.string() + " --out " +
                       (dir / "estimate").string() + " 2> " + err.string()),
            2);
  EXPECT_NE(ReadFile(err).find("byte offset 12: CRC-32 mismatch"), std::string::npos)
      << ReadFile(err);
  EXPECT_FALSE(fs::exists(dir / "estimate"));
}

// --robot names the arm that recorded a log, to mask it: an arm with another number of joints
// than the log's arm states is bad input, like any other contradicting input.
TEST(BadEstimateInput, RobotWithOtherJointsThanTheLogIsBadInputWithNoOutput) {
  const fs::path dir = ScratchDir("bad_estimate_robot");
  const fs::path log = dir / "three_joints.log";
  WriteGreyLog(log, /*num_arm_joints=*/3, /*frames=*/1);
  const fs::path err = dir / "stderr.txt";
  EXPECT_EQ(RunCommand(IpsimBinary() + " estimate " + log.string() + " --robot " + ScenarioDir() +
                       "/drawer_estimate.yaml --out " + (dir / "estimate").string() + " 2> " +
                       err.string()),
            2);
  EXPECT_NE(ReadFile(err).find("the recorded arm has 3 joints, the robot given 7"),
            std::string::npos)
      << ReadFile(err);
  EXPECT_FALSE(fs::exists(dir / "estimate"));
}

TEST(DivergingSimulation, IsRecordedWithItsOutputs) {
  const fs::path dir = ScratchDir("diverging");
  // 1e9 N on 2 kg: the kinetic energy blows through any physical bound within milliseconds.
  WriteFile(dir / "blowup.yaml",
            Replace(Replace(kValid, "values: [0, 5]", "values: [1.0e9, 1.0e9]"),
                    "        limits: {lower: 0.0, upper: 0.4}\n", ""));
  const Scenario scenario = LoadScenario((dir / "blowup.yaml").string());
  const RunOutcome outcome = RunScenario(scenario, (dir / "run").string());
  EXPECT_EQ(outcome.result.status, world::SimulationStatus::kDiverged);
  EXPECT_NE(outcome.result.message.find("kinetic energy"), std::string::npos)
      << outcome.result.message;
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(dir / "run" / "summary.json"));
  EXPECT_EQ(summary["status"], "diverged");
  EXPECT_TRUE(fs::exists(dir / "run" / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(dir / "run" / "report.html"));
  EXPECT_EQ(RunCommand(IpsimBinary() + " run " + (dir / "blowup.yaml").string() + " --out " +
                       (dir / "cli").string() + " > /dev/null 2>&1"),
            3);
}

/// The shipped robot scenario with `from` replaced by `to`, written next to the shipped scenarios'
/// robots/ folder so that its relative paths resolve.
fs::path RobotScenarioWith(const std::string& name, const std::string& from,
                           const std::string& to) {
  const fs::path dir = ScratchDir(name);
  std::string text = ReadFile(fs::path(ScenarioDir()) / "drawer_grasp.yaml");
  text = Replace(text, "arm_urdf: robots/wam7.urdf",
                 "arm_urdf: " + ScenarioDir() + "/robots/wam7.urdf");
  WriteFile(dir / "robot.yaml", Replace(text, from, to));
  return dir / "robot.yaml";
}

TEST(RobotAction, UnreachableActionIsRecordedAsInfeasible) {
  const fs::path file = RobotScenarioWith("robot_unreachable", "bar_center: [0.94, 0.0, 0.675]",
                                          "bar_center: [2.94, 0.0, 0.675]");
  const fs::path out = file.parent_path() / "run";
  EXPECT_EQ(RunCommand(IpsimBinary() + " run " + file.string() + " --out " + out.string() +
                       " > /dev/null 2>&1"),
            4);
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  EXPECT_EQ(summary["status"], "infeasible");
  EXPECT_EQ(summary["action"]["status"], "infeasible");
  EXPECT_NE(summary["action"]["message"].get<std::string>().find("unreachable"), std::string::npos);
  EXPECT_EQ(summary["joints"]["drawer_slide"]["final_q"], 0.0);
}

TEST(RobotAction, EstimatingAnUnreachableActionIsInfeasibleWithNoOutput) {
  const fs::path file = RobotScenarioWith("estimate_unreachable", "bar_center: [0.94, 0.0, 0.675]",
                                          "bar_center: [2.94, 0.0, 0.675]");
  const fs::path out = file.parent_path() / "estimate";
  EXPECT_EQ(RunCommand(IpsimBinary() + " estimate " + file.string() + " --out " + out.string() +
                       " > /dev/null 2>&1"),
            4);
  EXPECT_FALSE(fs::exists(out));
}

TEST(RobotAction, BadRobotInputNamesTheKey) {
  const struct {
    const char* from;
    const char* to;
    const char* key;
  } cases[] = {
      {"joint: drawer_slide", "joint: lid_hinge", "action.joint"},
      {"q0: [0.0, 0.6, 0.0, 1.6, 0.0, -0.6, 0.0]", "q0: [0.0, 0.6]", "world.robot.q0"},
      {"type: hook", "type: pinch", "action.grasp.type"},
  };
  for (const auto& bad : cases) {
    const fs::path file = RobotScenarioWith("robot_bad", bad.from, bad.to);
    try {
      LoadScenario(file.string());
      ADD_FAILURE() << "no error for " << bad.to;
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.key_path(), bad.key) << e.what();
    }
  }
  const fs::path missing_arm =
      RobotScenarioWith("robot_no_arm", "robots/wam7.urdf", "robots/absent.urdf");
  try {
    LoadScenario(missing_arm.string());
    ADD_FAILURE() << "no error for a missing arm URDF";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key_path(), "world.robot.arm_urdf") << e.what();
    EXPECT_NE(e.message().find("does not exist"), std::string::npos) << e.what();
  }
}

TEST(DivergingSimulation, StepBudgetStopsARunThatWouldNotFinish) {
  const fs::path dir = ScratchDir("step_budget");
  WriteFile(dir / "budget.yaml",
            Replace(kValid, "simulation: {duration: 0.5}",
                    "simulation: {duration: 100.0, integrator: {max_step: 0.001, max_steps: 50}}"));
  const Scenario scenario = LoadScenario((dir / "budget.yaml").string());
  const RunOutcome outcome = RunScenario(scenario, (dir / "run").string());
  EXPECT_EQ(outcome.result.status, world::SimulationStatus::kDiverged);
  EXPECT_NE(outcome.result.message.find("step budget"), std::string::npos);
  EXPECT_LT(outcome.result.end_time, 1.0);
}

}  // namespace
}  // namespace ipsim::app
