#pragma once

/// @file
/// Random point sets for the estimator's tests on exact synthetic features.

#include <vector>

#include <Eigen/Core>

#include "common/random.h"

namespace ipsim::testing {

/// `n` points drawn uniformly in the axis-aligned box of `extent` (edge lengths) about `centre`.
inline std::vector<Eigen::Vector3d> Cloud(common::SplitMix64& rng, int n,
                                          const Eigen::Vector3d& centre,
                                          const Eigen::Vector3d& extent) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i)
    points.push_back(centre + Eigen::Vector3d(rng.Uniform01() - 0.5, rng.Uniform01() - 0.5,
                                              rng.Uniform01() - 0.5)
                                  .cwiseProduct(extent));
  return points;
}

}  // namespace ipsim::testing
