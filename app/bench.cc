#include "app/bench.h"

#include <algorithm>
#include <chrono>

#include "app/scenario.h"

namespace ipsim::app {

std::vector<WorldBenchmark> BenchWorld(const std::vector<std::string>& scenario_files,
                                       int repetitions) {
  std::vector<WorldBenchmark> results;
  for (const std::string& file : scenario_files) {
    const Scenario scenario = LoadScenario(file);
    std::vector<double> wall_ms;
    WorldBenchmark bench;
    bench.scenario = scenario.name;
    bench.repetitions = repetitions;
    for (int r = 0; r < repetitions; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const world::SimulationResult result =
          world::Simulate(scenario.object, scenario.interactions, scenario.simulation);
      const auto stop = std::chrono::steady_clock::now();
      wall_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
      bench.simulated_seconds = result.end_time;
      bench.steps = result.steps;
    }
    std::sort(wall_ms.begin(), wall_ms.end());
    const size_t n = wall_ms.size();
    bench.median_wall_ms = n % 2 ? wall_ms[n / 2] : 0.5 * (wall_ms[n / 2 - 1] + wall_ms[n / 2]);
    bench.ms_per_sim_second = bench.median_wall_ms / bench.simulated_seconds;
    results.push_back(bench);
  }
  return results;
}

nlohmann::json ToJson(const std::vector<WorldBenchmark>& results) {
  nlohmann::json scenarios = nlohmann::json::object();
  for (const WorldBenchmark& bench : results) {
    scenarios[bench.scenario] = {{"ms_per_sim_second", bench.ms_per_sim_second},
                                 {"median_wall_ms", bench.median_wall_ms},
                                 {"simulated_seconds", bench.simulated_seconds},
                                 {"repetitions", bench.repetitions},
                                 {"steps", bench.steps}};
  }
  return {{"benchmark", "world"}, {"scenarios", scenarios}};
}

}  // namespace ipsim::app
