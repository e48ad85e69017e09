#include <string>

#include "app/scenario.h"
#include "fuzz/fuzz_targets.h"

namespace ipsim::fuzz {

void ScenarioTarget(std::span<const std::uint8_t> bytes) {
  static const std::string file_name =
      std::string(IPSIM_SOURCE_ROOT) + "/scenarios/fuzz-input.yaml";
  const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  app::Scenario scenario;
  try {
    scenario = app::ParseScenario(text, file_name);
  } catch (const app::ScenarioError&) {
    return;
  }
  const std::string resolved = app::ToResolvedYaml(scenario);
  // Throws ScenarioError (here: a bug) if the resolved scenario does not load again.
  (void)app::ParseScenario(resolved, file_name);
}

}  // namespace ipsim::fuzz
