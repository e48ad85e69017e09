#include "selector/samplers.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "selector/gaussian_process.h"
#include "selector/local_penalization.h"

namespace ipsim::selector {
namespace {

/// Uniform over the mesh's area, each action from its own stream.
std::vector<ActionVector> UniformBatch(const ActionSpace& space, int batch_size,
                                       std::uint64_t seed) {
  std::vector<ActionVector> batch;
  batch.reserve(batch_size);
  for (int k = 0; k < batch_size; ++k) {
    common::SplitMix64 rng(common::DeriveSeed(seed, static_cast<std::uint64_t>(k)));
    batch.push_back(space.SampleUniform(rng));
  }
  return batch;
}

/// The indices of the history's actions, best first (earlier first on ties).
std::vector<size_t> Ranking(const History& history) {
  std::vector<size_t> order(history.value.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return history.value[a] > history.value[b]; });
  return order;
}

class RandomSampler : public Sampler {
 public:
  explicit RandomSampler(const ActionSpace& space) : space_(space) {}
  std::vector<ActionVector> ProposeBatch(int, int batch_size, const History&,
                                         std::uint64_t seed) const override {
    return UniformBatch(space_, batch_size, seed);
  }

 private:
  const ActionSpace& space_;
};

class EvolutionStrategy : public Sampler {
 public:
  EvolutionStrategy(const ActionSpace& space, const SamplerOptions& options)
      : space_(space), options_(options) {}
  std::vector<ActionVector> ProposeBatch(int batch, int batch_size, const History& history,
                                         std::uint64_t seed) const override {
    if (batch == 0 || history.x.empty()) return UniformBatch(space_, batch_size, seed);
    // Linear in the batch index, from initial_std at the second batch to initial_std / (N - 1)
    // at the last.
    const int last = std::max(2, options_.batches);
    const double std =
        options_.es_initial_std * std::max(1.0, static_cast<double>(last - batch)) / (last - 1);
    const std::vector<size_t> ranking = Ranking(history);
    const size_t parents = std::min<size_t>(ranking.size(), static_cast<size_t>(batch_size));
    std::vector<ActionVector> proposals;
    proposals.reserve(batch_size);
    for (int k = 0; k < batch_size; ++k) {
      common::SplitMix64 rng(common::DeriveSeed(seed, static_cast<std::uint64_t>(k)));
      ActionVector x = history.x[ranking[static_cast<size_t>(k) % parents]];
      for (int i = 0; i < kActionDimension; ++i) x[i] += std * common::StandardNormal(rng);
      proposals.push_back(space_.Project(x));
    }
    return proposals;
  }

 private:
  const ActionSpace& space_;
  SamplerOptions options_;
};

class LocallyPenalizedBo : public Sampler {
 public:
  LocallyPenalizedBo(const ActionSpace& space, const SamplerOptions& options)
      : space_(space), options_(options) {}

  std::vector<ActionVector> ProposeBatch(int batch, int batch_size, const History& history,
                                         std::uint64_t seed) const override {
    if (batch == 0 || history.x.size() < 3) return UniformBatch(space_, batch_size, seed);
    // Until some action moved the joint the GP has no signal: its acquisition is its variance,
    // which sends whole batches to the borders of the box, where little is reachable. The prior's
    // draws fill the space better.
    if (!(*std::max_element(history.value.begin(), history.value.end()) > 0.0))
      return UniformBatch(space_, batch_size, seed);
    // The GP on at most gp_max_points actions: the best half of them, where the maxima are, and
    // the rest spread evenly over the ranking, so that it also knows where the objective is low.
    const std::vector<size_t> ranking = Ranking(history);
    const size_t budget = static_cast<size_t>(std::max(4, options_.gp_max_points));
    std::vector<size_t> used;
    if (ranking.size() <= budget) {
      used = ranking;
    } else {
      const size_t top = budget / 2;
      used.assign(ranking.begin(), ranking.begin() + top);
      const size_t rest = ranking.size() - top, spread = budget - top;
      for (size_t i = 0; i < spread; ++i) used.push_back(ranking[top + i * rest / spread]);
    }
    std::vector<Eigen::VectorXd> x;
    std::vector<double> y;
    for (size_t i : used) {
      x.push_back(history.x[i]);
      y.push_back(history.value[i]);
    }
    const GaussianProcess gp = GaussianProcess::Fit(x, y);
    const UpperConfidenceBound acquisition{options_.ucb_kappa};

    // Candidates uniform over the space, from a stream of their own.
    const std::vector<ActionVector> candidates =
        UniformBatch(space_, options_.bo_candidates, common::DeriveSeed(seed, 0xB0ULL));
    std::vector<Eigen::VectorXd> points(candidates.begin(), candidates.end());
    points.insert(points.end(), x.begin(), x.end());
    const double lipschitz = EstimateLipschitz(gp, points);
    // M, the maximum: the best value seen, or the GP mean's largest where it overshoots it. A
    // point whose mean lies above M would get no penalizer at all (z > 0 at its centre).
    double best = history.value[ranking.front()];
    for (const Eigen::VectorXd& p : points) best = std::max(best, gp.Mean(p));
    std::vector<double> value(candidates.size());
    for (size_t c = 0; c < candidates.size(); ++c)
      value[c] = LogPenalizedAcquisition(gp, candidates[c], {}, lipschitz, best, acquisition);

    std::vector<PenalizedPoint> chosen;
    std::vector<ActionVector> proposals;
    for (int k = 0; k < batch_size; ++k) {
      // The best few candidates under the current penalizers, refined by projected ascent.
      std::vector<size_t> order(candidates.size());
      std::iota(order.begin(), order.end(), 0);
      const size_t starts = std::min<size_t>(order.size(), options_.bo_local_starts);
      std::partial_sort(order.begin(), order.begin() + starts, order.end(),
                        [&](size_t a, size_t b) {
                          return value[a] > value[b] || (value[a] == value[b] && a < b);
                        });
      ActionVector best_x = candidates[order[0]];
      double best_value = value[order[0]];
      for (size_t s = 0; s < starts; ++s) {
        ActionVector x_s = candidates[order[s]];
        double v_s = value[order[s]];
        Eigen::VectorXd gradient;
        double step = 0.05;
        for (int iteration = 0; iteration < options_.bo_local_steps && step > 1e-3; ++iteration) {
          LogPenalizedAcquisition(gp, x_s, chosen, lipschitz, best, acquisition, &gradient);
          if (!(gradient.norm() > 0.0)) break;
          const ActionVector trial =
              space_.Project(x_s + step * ActionVector(gradient.normalized()));
          const double v_trial =
              LogPenalizedAcquisition(gp, trial, chosen, lipschitz, best, acquisition);
          if (v_trial > v_s) {
            x_s = trial;
            v_s = v_trial;
            step *= 1.5;
          } else {
            step *= 0.5;
          }
        }
        if (v_s > best_value) {
          best_value = v_s;
          best_x = x_s;
        }
      }
      proposals.push_back(best_x);
      PenalizedPoint point{best_x, gp.Mean(best_x), gp.Variance(best_x)};
      for (size_t c = 0; c < candidates.size(); ++c)
        value[c] += LogPenalizer(candidates[c], point, lipschitz, best);
      chosen.push_back(std::move(point));
    }
    return proposals;
  }

 private:
  const ActionSpace& space_;
  SamplerOptions options_;
};

}  // namespace

const char* ToString(SamplerKind kind) {
  switch (kind) {
    case SamplerKind::kRandom:
      return "random";
    case SamplerKind::kEvolutionStrategy:
      return "es";
    case SamplerKind::kBayesianOptimization:
      return "bo";
  }
  return "unknown";
}

std::optional<SamplerKind> ParseSamplerKind(const std::string& name) {
  for (SamplerKind kind :
       {SamplerKind::kRandom, SamplerKind::kEvolutionStrategy, SamplerKind::kBayesianOptimization})
    if (name == ToString(kind)) return kind;
  return std::nullopt;
}

std::unique_ptr<Sampler> MakeSampler(SamplerKind kind, const ActionSpace& space,
                                     const SamplerOptions& options) {
  switch (kind) {
    case SamplerKind::kRandom:
      return std::make_unique<RandomSampler>(space);
    case SamplerKind::kEvolutionStrategy:
      return std::make_unique<EvolutionStrategy>(space, options);
    case SamplerKind::kBayesianOptimization:
      return std::make_unique<LocallyPenalizedBo>(space, options);
  }
  return nullptr;
}

}  // namespace ipsim::selector
