#pragma once

/// @file
/// Batch Bayesian optimization by local penalization (González, Dai, Hennig and Lawrence,
/// "Batch Bayesian Optimization via Local Penalization", AISTATS 2016): the points of a batch are
/// chosen one after the other as maximizers of the acquisition multiplied by a penalizer around
/// each point already chosen, whose radius comes from a Lipschitz constant of the objective.

#include <vector>

#include <Eigen/Core>

#include "selector/gaussian_process.h"

namespace ipsim::selector {

/// A point already in the batch, with what the GP says about it.
struct PenalizedPoint {
  Eigen::VectorXd x;
  double mean = 0.0;      ///< μ(x_j).
  double variance = 0.0;  ///< σ²(x_j), the posterior variance (not its square root).
};

/// The local penalizer φ(x; x_j) = ½ erfc(-z), z = (L ‖x - x_j‖ - M + μ(x_j)) / √(2 σ²(x_j)):
/// the probability that x lies outside the ball around x_j that holds no maximum, given a
/// Lipschitz constant L and the maximum M. Returns log φ (finite far into the tails), and its
/// gradient in x if `gradient` is set (with the direction factor (x - x_j) / ‖x - x_j‖; zero at
/// x = x_j).
double LogPenalizer(const Eigen::VectorXd& x, const PenalizedPoint& point, double lipschitz,
                    double best, Eigen::VectorXd* gradient = nullptr);

/// The acquisition a batch maximizes: the softplus of the upper confidence bound
/// μ(x) + κ σ(x), standardized by the GP's targets (positive, as the penalizers' product
/// requires).
struct UpperConfidenceBound {
  double kappa = 2.0;
};

/// log(g(UCB(x)) Π_j φ(x; x_j)), g the softplus, and its gradient in x if `gradient` is set.
double LogPenalizedAcquisition(const GaussianProcess& gp, const Eigen::VectorXd& x,
                               const std::vector<PenalizedPoint>& batch, double lipschitz,
                               double best, const UpperConfidenceBound& acquisition,
                               Eigen::VectorXd* gradient = nullptr);

/// L: the largest norm of the GP mean's gradient over `points` (González et al., section 3.2),
/// floored at a small positive value so that penalizers never vanish.
double EstimateLipschitz(const GaussianProcess& gp, const std::vector<Eigen::VectorXd>& points);

}  // namespace ipsim::selector
