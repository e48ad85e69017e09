#include "selector/hand_fit.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ipsim::selector {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool FitsAt(const ActionSpace& space, const std::vector<world::HandClearance>& models,
            const ActionVector& x, const SurfacePoint& surface, double tolerance) {
  const common::Pose X_WH = space.ToAction(x, surface).X_WG;
  for (const world::HandClearance& model : models)
    if (model.Fits(X_WH, tolerance)) return true;
  return false;
}

}  // namespace

bool HandFits(const ActionSpace& space, const std::vector<world::HandClearance>& models,
              const ActionVector& x, double tolerance) {
  return FitsAt(space, models, x, space.Surface(x), tolerance);
}

std::optional<ActionVector> FitHand(const ActionSpace& space,
                                    const std::vector<world::HandClearance>& models,
                                    const ActionVector& x, const HandFitOptions& options) {
  const ActionVector start = space.Project(x);
  const SurfacePoint surface = space.Surface(start);
  if (FitsAt(space, models, start, surface, options.tolerance)) return start;
  // The approach's disc points: towards the centre (straight in) from x's, and a ring.
  const Eigen::Vector2d centre(0.5, 0.5);
  const Eigen::Vector2d own = start.segment<2>(3) - centre;
  std::vector<Eigen::Vector2d> discs;
  for (double scale : {1.0, 2.0 / 3.0, 1.0 / 3.0, 0.0}) discs.push_back(centre + scale * own);
  for (int d = 0; d < options.tilt_directions; ++d) {
    const double angle = 2.0 * kPi * d / options.tilt_directions;
    discs.push_back(centre + (0.5 / 3.0) * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  std::vector<ActionVector> candidates;
  std::vector<double> distance;
  const int rolls = std::max(1, options.roll_steps);
  for (const Eigen::Vector2d& disc : discs)
    for (int r = 0; r < rolls; ++r) {
      // Offsets of up to half a turn either way; a roll parameter and that plus one are the
      // same hand.
      const int offset = (r + 1) / 2 * (r % 2 == 0 ? -1 : 1);
      double roll = start[5] + static_cast<double>(offset) / rolls;
      roll -= std::floor(roll);
      ActionVector candidate = start;
      candidate.segment<2>(3) = disc;
      candidate[5] = roll;
      const double d_roll = static_cast<double>(std::abs(offset)) / rolls;
      candidates.push_back(candidate);
      distance.push_back(std::hypot((disc - start.segment<2>(3)).norm(), d_roll));
    }
  std::vector<size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return distance[a] < distance[b]; });
  for (size_t i : order)
    if (FitsAt(space, models, candidates[i], surface, options.tolerance)) return candidates[i];
  return std::nullopt;
}

}  // namespace ipsim::selector
