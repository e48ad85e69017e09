// Determinism: the same scenario and build give byte-identical outputs.

#include <gtest/gtest.h>

#include "app/run.h"
#include "app/scenario.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

using ipsim::testing::ReadFile;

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

}  // namespace
}  // namespace ipsim::app
