// Determinism: the same scenario and build give byte-identical outputs.

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "app/run.h"
#include "app/scenario.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

using ipsim::testing::FirstTreeDifference;
using ipsim::testing::IpsimBinary;
using ipsim::testing::ListFilesRecursively;
using ipsim::testing::ReadFile;
using ipsim::testing::RunCommand;
using ipsim::testing::ScenarioDir;
using ipsim::testing::ScratchDir;

TEST(Determinism, TwoRunsGiveByteIdenticalOutputs) {
  for (const char* name : {"drawer", "cabinet", "drawer_grasp"}) {
    SCOPED_TRACE(name);
    const auto dir = ipsim::testing::ScratchDir(std::string("determinism_") + name);
    const Scenario scenario = LoadScenario(ipsim::testing::ScenarioDir() + "/" + name + ".yaml");
    RunScenario(scenario, (dir / "a").string());
    RunScenario(scenario, (dir / "b").string());
    for (const char* file :
         {"summary.json", "timeseries.csv", "scenario.resolved.yaml", "report.html"}) {
      const std::string a = ReadFile(dir / "a" / file);
      EXPECT_FALSE(a.empty()) << file;
      EXPECT_EQ(a, ReadFile(dir / "b" / file)) << file;
    }
    // And every other file the run wrote (frames/ and interaction.log where there are any).
    const auto difference = FirstTreeDifference(dir / "a", dir / "b");
    EXPECT_FALSE(difference.has_value()) << *difference;
  }
}

TEST(Determinism, CommandLineRunMatchesLibraryRun) {
  const auto dir = ipsim::testing::ScratchDir("determinism_cli");
  const std::string file = ipsim::testing::ScenarioDir() + "/door.yaml";
  RunScenario(LoadScenario(file), (dir / "library").string());
  ASSERT_EQ(ipsim::testing::RunCommand(ipsim::testing::IpsimBinary() + " run " + file + " --out " +
                                       (dir / "cli").string() + " > /dev/null"),
            0);
  EXPECT_EQ(ReadFile(dir / "library" / "timeseries.csv"), ReadFile(dir / "cli" / "timeseries.csv"));
  EXPECT_EQ(ReadFile(dir / "library" / "summary.json"), ReadFile(dir / "cli" / "summary.json"));
}

// The helpers the comparisons above rely on: a missing output fails the test instead of reading
// as an empty string equal to another missing one, and a tree comparison names what differs.
TEST(TestSupport, ReadingAMissingFileFailsTheTest) {
  EXPECT_NONFATAL_FAILURE(ReadFile("/nonexistent/ipsim/summary.json"), "no such file");
}

TEST(TestSupport, FirstTreeDifferenceNamesTheFileThatDiffers) {
  const auto dir = ScratchDir("tree_difference");
  for (const char* side : {"a", "b"}) {
    std::filesystem::create_directories(dir / side / "frames");
    ipsim::testing::WriteFile(dir / side / "summary.json", "{}");
    ipsim::testing::WriteFile(dir / side / "frames" / "rgb_0000.png", "same");
  }
  EXPECT_FALSE(FirstTreeDifference(dir / "a", dir / "b").has_value());
  ipsim::testing::WriteFile(dir / "b" / "frames" / "rgb_0000.png", "sane");
  const auto differs = FirstTreeDifference(dir / "a", dir / "b");
  ASSERT_TRUE(differs.has_value());
  EXPECT_EQ(*differs, "frames/rgb_0000.png differs first at byte 2 (4 vs 4 bytes)");
  ipsim::testing::WriteFile(dir / "b" / "interaction.log", "");
  const auto extra = FirstTreeDifference(dir / "a", dir / "b");
  ASSERT_TRUE(extra.has_value());
  EXPECT_EQ(*extra, "interaction.log is in " + (dir / "b").string() + " only");
}

/// Runs `ipsim run scenario --out dir` in a process of its own; its output goes to dir.txt.
void RunInOwnProcess(const std::string& scenario, const std::filesystem::path& dir) {
  const std::string log = dir.string() + ".txt";
  ASSERT_EQ(RunCommand(IpsimBinary() + " run " + scenario + " --out " + dir.string() + " > " + log +
                       " 2>&1"),
            0)
      << ReadFile(log);
}

// Two processes (no state shared through the process: RNG streams, renderer contexts, thread
// pools) running the same scenario write the same run directory, byte for byte, every file:
// frames/ and interaction.log included. drawer_grasp is the shipped scenario with the robot, the
// camera, frames and the interaction log (6 frames, 13 MB); a run takes about 6 s of CPU.
TEST(Determinism, SeparateProcessesWriteByteIdenticalRunDirectories) {
  const auto dir = ScratchDir("determinism_processes");
  const std::string scenario = ScenarioDir() + "/drawer_grasp.yaml";
  RunInOwnProcess(scenario, dir / "a");
  RunInOwnProcess(scenario, dir / "b");
  const std::vector<std::string> files = ListFilesRecursively(dir / "a");
  const auto has = [&](const std::string& name) {
    return std::find(files.begin(), files.end(), name) != files.end();
  };
  for (const char* name :
       {"summary.json", "timeseries.csv", "scenario.resolved.yaml", "report.html",
        "interaction.log", "frames/rgb_0000.png", "frames/depth_0000.png"}) {
    EXPECT_TRUE(has(name)) << name << " is missing from the run directory";
  }
  const auto difference = FirstTreeDifference(dir / "a", dir / "b");
  EXPECT_FALSE(difference.has_value()) << *difference;
}

}  // namespace
}  // namespace ipsim::app
