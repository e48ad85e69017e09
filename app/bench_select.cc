#include "app/bench_select.h"

#include <algorithm>
#include <chrono>
#include <map>

#include "app/estimate.h"
#include "app/run.h"
#include "app/scenario.h"
#include "app/select.h"

namespace ipsim::app {

SelectBenchmark BenchSelect(int seeds, const selector::SelectorOptions& options,
                            const std::function<void(const std::string&)>& progress) {
  SelectBenchmark bench;
  bench.options = options;
  const Scenario scenario = LoadScenario(ShippedScenarioDir() + "/drawer_estimate.yaml");
  if (progress) progress("estimating from drawer_estimate's demonstration");
  const EstimateResult estimate = EstimateFromScenario(scenario, EstimateOptions{});
  for (int seed = 1; seed <= seeds; ++seed)
    for (selector::SamplerKind kind :
         {selector::SamplerKind::kRandom, selector::SamplerKind::kEvolutionStrategy,
          selector::SamplerKind::kBayesianOptimization}) {
      selector::SelectorOptions run_options = options;
      run_options.sampler = kind;
      const auto start = std::chrono::steady_clock::now();
      const SelectResult result = SelectOnEstimate(scenario, estimate, run_options,
                                                   static_cast<std::uint64_t>(seed), progress);
      SelectBenchmarkRun run;
      run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      run.sampler = selector::ToString(kind);
      run.seed = static_cast<std::uint64_t>(seed);
      run.batches = result.selection.batches;
      if (result.selection.best >= 0) {
        run.best = result.selection.actions[result.selection.best].expected_delta_q;
        run.grasp_type = result.grasp_types[result.selection.best];
      }
      for (const selector::BatchSummary& b : run.batches) {
        run.feasible += b.feasible;
        run.repaired += b.repaired;
        run.dropped += b.dropped;
      }
      if (progress)
        progress(run.sampler + " seed " + std::to_string(seed) + ": best " +
                 std::to_string(run.best) + " (" + run.grasp_type + "), " +
                 std::to_string(run.seconds) + " s");
      bench.runs.push_back(std::move(run));
    }
  return bench;
}

nlohmann::json ToJson(const SelectBenchmark& bench) {
  nlohmann::json json;
  json["benchmark"] = "select";
  json["object"] = "drawer";
  json["models"] = bench.options.models;
  json["batches"] = bench.options.batches;
  json["batch_size"] = bench.options.batch_size;
  json["threads"] = bench.options.threads;
  std::map<std::string, std::vector<const SelectBenchmarkRun*>> by_sampler;
  std::map<std::uint64_t, double> best_per_seed;
  for (const SelectBenchmarkRun& run : bench.runs) {
    by_sampler[run.sampler].push_back(&run);
    for (const selector::BatchSummary& b : run.batches)
      best_per_seed[run.seed] = std::max(best_per_seed[run.seed], b.best);
  }
  std::map<std::string, std::vector<double>> top100_at;  // Per sampler, per batch: mean.
  for (const auto& [sampler, runs] : by_sampler) {
    nlohmann::json batches = nlohmann::json::array();
    for (int b = 0; b < bench.options.batches; ++b) {
      double top = 0.0, tenth = 0.0, best = 0.0;
      int count = 0;
      for (const SelectBenchmarkRun* run : runs)
        if (b < static_cast<int>(run->batches.size())) {
          top += run->batches[b].top100_mean;
          tenth += run->batches[b].tenth_best;
          best += run->batches[b].best;
          ++count;
        }
      if (count == 0) break;
      batches.push_back(
          {{"top100_mean", top / count}, {"tenth_best", tenth / count}, {"best", best / count}});
      top100_at[sampler].push_back(top / count);
    }
    nlohmann::json per_seed = nlohmann::json::array();
    for (const SelectBenchmarkRun* run : runs) {
      nlohmann::json rows = nlohmann::json::array();
      for (const selector::BatchSummary& b : run->batches)
        rows.push_back({{"top100_mean", b.top100_mean},
                        {"tenth_best", b.tenth_best},
                        {"best", b.best},
                        {"seconds", b.seconds},
                        {"simulate_seconds", b.simulate_seconds}});
      per_seed.push_back({{"seed", run->seed},
                          {"batches", rows},
                          {"best", run->best},
                          {"grasp_type", run->grasp_type},
                          {"seconds", run->seconds},
                          {"feasible", run->feasible},
                          {"repaired", run->repaired},
                          {"dropped", run->dropped}});
    }
    double sampler_seconds = 0.0;
    for (const SelectBenchmarkRun* run : runs) sampler_seconds += run->seconds;
    json["samplers"][sampler] = {{"batches", batches},
                                 {"per_seed", per_seed},
                                 {"seconds_per_selection", sampler_seconds / runs.size()}};
  }
  // Batches BO needed to reach 95 % of the best any sampler found for the same seed.
  int worst = 0;
  nlohmann::json per_seed = nlohmann::json::array();
  for (const SelectBenchmarkRun* run : by_sampler["bo"]) {
    int reached = -1;
    for (size_t b = 0; b < run->batches.size(); ++b)
      if (run->batches[b].best >= 0.95 * best_per_seed[run->seed]) {
        reached = static_cast<int>(b) + 1;
        break;
      }
    per_seed.push_back(reached);
    worst = (reached < 0 || worst < 0) ? -1 : std::max(worst, reached);
  }
  json["bo_batches_to_95"] = by_sampler["bo"].empty() ? -1 : worst;
  // The default selection is BO's.
  json["seconds_per_selection"] = json["samplers"].contains("bo")
                                      ? json["samplers"]["bo"]["seconds_per_selection"]
                                      : nlohmann::json(nullptr);
  json["bo_batches_to_95_per_seed"] = per_seed;
  if (bench.options.batches >= 5 && top100_at.count("random")) {
    const double random = top100_at["random"].at(4);
    if (top100_at.count("es")) json["es_above_random_at_batch_5"] = top100_at["es"].at(4) > random;
    if (top100_at.count("bo")) json["bo_above_random_at_batch_5"] = top100_at["bo"].at(4) > random;
  }
  return json;
}

}  // namespace ipsim::app
