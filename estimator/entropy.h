#pragma once

/// @file
/// Entropies of the parts of a belief: a discrete distribution and a Gaussian.

#include <span>

#include <Eigen/Core>

namespace ipsim::estimator {

/// Shannon entropy -Σ p log p in nats of the probabilities `p` (zeros contribute nothing).
double CategoricalEntropy(std::span<const double> p);

/// Differential entropy ½ log det(2πe Σ) in nats of a Gaussian with covariance `covariance`
/// (0 for an empty matrix). Requires a symmetric positive definite matrix; eigenvalues below
/// 1e-300 are clamped there so that a degenerate direction gives a very negative, finite value.
double GaussianEntropy(const Eigen::MatrixXd& covariance);

}  // namespace ipsim::estimator
