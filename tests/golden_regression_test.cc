// Golden regression: every shipped scenario, run afresh, matches its approved outputs in the
// three tiers of DESIGN.md. `ipsim golden update` rewrites them after an intended change.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "app/run.h"
#include "app/scenario.h"
#include "test_support.h"

namespace ipsim::app {
namespace {

std::vector<std::string> ShippedScenarioNames() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(ipsim::testing::ScenarioDir()))
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

class GoldenRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenRegression, MatchesGoldenFiles) {
  const Scenario scenario =
      LoadScenario(ipsim::testing::ScenarioDir() + "/" + GetParam() + ".yaml");
  const GoldenResult result = CheckGolden(scenario);
  std::string report;
  for (const std::string& failure : result.failures) report += failure + "\n";
  EXPECT_TRUE(result.ok) << report;
}

INSTANTIATE_TEST_SUITE_P(Shipped, GoldenRegression, ::testing::ValuesIn(ShippedScenarioNames()),
                         [](const auto& info) { return info.param; });

TEST(GoldenRegression, EveryShippedScenarioHasAGoldenFolder) {
  for (const std::string& name : ShippedScenarioNames()) {
    const Scenario scenario = LoadScenario(ipsim::testing::ScenarioDir() + "/" + name + ".yaml");
    for (const char* file : kGoldenFiles)
      EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(scenario.golden.dir) / file))
          << name << ": " << file;
  }
}

}  // namespace
}  // namespace ipsim::app
