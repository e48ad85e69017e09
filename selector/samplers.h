#pragma once

/// @file
/// The three ways Algorithm 1 proposes a batch of actions (paper, section III-C): random
/// mesh-based sampling, an evolution strategy around the best actions so far, and batch Bayesian
/// optimization with local penalization.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "selector/action_space.h"

namespace ipsim::selector {

/// Which sampler.
enum class SamplerKind { kRandom, kEvolutionStrategy, kBayesianOptimization };

/// "random", "es", "bo".
const char* ToString(SamplerKind kind);
/// The kind named by ToString(), or unset.
std::optional<SamplerKind> ParseSamplerKind(const std::string& name);

/// Every action evaluated so far and its objective (the expected Δq), in evaluation order.
struct History {
  std::vector<ActionVector> x;
  std::vector<double> value;
};

/// Parameters of the samplers.
struct SamplerOptions {
  int batches = 10;  ///< N_batches: the evolution strategy's noise reaches its floor at the last.
  /// The evolution strategy's mutation standard deviation at the second batch, in the unit box;
  /// it falls linearly to initial_std / (batches - 1) at the last.
  double es_initial_std = 0.1;
  double ucb_kappa = 2.0;    ///< The UCB's weight of the posterior's standard deviation.
  int bo_candidates = 1000;  ///< Uniform draws the acquisition is evaluated on per batch.
  int bo_local_starts = 3;   ///< Best candidates refined by projected gradient ascent.
  int bo_local_steps = 10;   ///< Ascent steps per refinement.
  int gp_max_points = 300;   ///< The GP conditions on the best this many actions at most.
};

/// Proposes batches. Deterministic: a batch depends only on the history, the batch index and
/// the seed.
class Sampler {
 public:
  virtual ~Sampler() = default;
  /// `batch_size` actions for batch `batch` (from 0), every one in the action space
  /// (ActionSpace::Project()).
  virtual std::vector<ActionVector> ProposeBatch(int batch, int batch_size, const History& history,
                                                 std::uint64_t seed) const = 0;
};

/// The sampler of `kind` on `space` (which must outlive it). Every kind draws its first batch
/// uniformly (ActionSpace::SampleUniform); batch BO also does while no action so far has a
/// positive objective, since a GP fitted to zeros has nothing to say.
std::unique_ptr<Sampler> MakeSampler(SamplerKind kind, const ActionSpace& space,
                                     const SamplerOptions& options);

}  // namespace ipsim::selector
