#pragma once

/// @file
/// `ipsim bench select`: the paper's Fig. 6 on the shipped drawer. The three samplers select
/// from the belief of drawer_estimate's demonstration over several seeds; per batch, the mean Δq
/// of the best 100 actions so far and the 10th best; and the wall time of a selection.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "selector/selector.h"

namespace ipsim::app {

/// One selection of the benchmark.
struct SelectBenchmarkRun {
  std::string sampler;
  std::uint64_t seed = 0;
  std::vector<selector::BatchSummary> batches;
  double seconds = 0.0;    ///< Wall time of the selection (the estimate excluded).
  std::string grasp_type;  ///< Of a*.
  double best = 0.0;       ///< a*'s expected Δq.
  int feasible = 0, repaired = 0, dropped = 0;
};

/// Everything the benchmark ran, with its settings.
struct SelectBenchmark {
  selector::SelectorOptions options;
  std::vector<SelectBenchmarkRun> runs;  ///< Per seed, random, es, bo.
};

/// Estimates drawer_estimate's demonstration once, then selects with each sampler for seeds
/// 1..seeds (`options` gives N_model, N_batches, N_batchsize and the threads). `progress`, if set,
/// receives a line per batch and per selection.
SelectBenchmark BenchSelect(int seeds, const selector::SelectorOptions& options,
                            const std::function<void(const std::string&)>& progress);

/// {"benchmark": "select", "samplers": {name: {"batches": [{"top100_mean", "tenth_best", "best"}
/// (means over the seeds)], "per_seed": [...]}}, "bo_batches_to_95": the most batches any seed's
/// BO took to reach 95 % of the best Δq any sampler found for that seed (-1 if one never did),
/// "bo_batches_to_95_per_seed", "seconds_per_selection" (BO's, the default sampler's, mean over
/// the seeds; per sampler under samplers.<name>), "es_above_random_at_batch_5",
/// "bo_above_random_at_batch_5" (mean top-100 Δq at batch 5, when there are 5 batches)}.
nlohmann::json ToJson(const SelectBenchmark& bench);

}  // namespace ipsim::app
