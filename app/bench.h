#pragma once

/// @file
/// Benchmarks of the testbed (`ipsim bench ...`): wall-clock figures, never asserted in tests.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ipsim::app {

/// Wall time of simulating one scenario, median over repetitions.
struct WorldBenchmark {
  std::string scenario;
  double simulated_seconds = 0.0;
  double median_wall_ms = 0.0;
  double ms_per_sim_second = 0.0;  ///< median_wall_ms / simulated_seconds.
  int repetitions = 0;
  long steps = 0;  ///< Integrator steps of one run.
};

/// Simulates each scenario file (no outputs written) `repetitions` times on this thread.
std::vector<WorldBenchmark> BenchWorld(const std::vector<std::string>& scenario_files,
                                       int repetitions);

/// {"benchmark": "world", "scenarios": {name: {"ms_per_sim_second": ..., ...}}}.
nlohmann::json ToJson(const std::vector<WorldBenchmark>& results);

}  // namespace ipsim::app
