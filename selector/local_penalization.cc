#include "selector/local_penalization.h"

#include <algorithm>
#include <cmath>

namespace ipsim::selector {
namespace {

constexpr double kSqrtPi = 1.7724538509055159;

/// log(½ erfc(w)) and its derivative in w, accurate for large w where erfc underflows.
void LogHalfErfc(double w, double* value, double* derivative) {
  if (w < 25.0) {
    const double half_erfc = 0.5 * std::erfc(w);
    *value = std::log(half_erfc);
    *derivative = -std::exp(-w * w) / (kSqrtPi * half_erfc);
    return;
  }
  // erfc(w) = exp(-w²) / (w √π) (1 - 1/(2w²) + 3/(4w⁴) - ...).
  const double w2 = w * w;
  const double series = 1.0 - 0.5 / w2 + 0.75 / (w2 * w2);
  *value = std::log(0.5) - w2 - std::log(w * kSqrtPi) + std::log(series);
  const double series_derivative = (1.0 / (w2 * w) - 3.0 / (w2 * w2 * w)) / series;
  *derivative = -2.0 * w - 1.0 / w + series_derivative;
}

/// log(softplus(a)) and its derivative in a.
void LogSoftplus(double a, double* value, double* derivative) {
  const double softplus = a > 30.0 ? a : std::log1p(std::exp(a));
  const double sigmoid = 1.0 / (1.0 + std::exp(-a));
  if (softplus > 1e-300) {
    *value = std::log(softplus);
    *derivative = sigmoid / softplus;
  } else {
    // softplus(a) = exp(a) far below zero.
    *value = a;
    *derivative = 1.0;
  }
}

}  // namespace

double LogPenalizer(const Eigen::VectorXd& x, const PenalizedPoint& point, double lipschitz,
                    double best, Eigen::VectorXd* gradient) {
  const Eigen::VectorXd difference = x - point.x;
  const double distance = difference.norm();
  const double scale = std::sqrt(2.0 * std::max(point.variance, 1e-12));
  const double z = (lipschitz * distance - best + point.mean) / scale;
  double value = 0.0, derivative = 0.0;
  // φ = ½ erfc(-z).
  LogHalfErfc(-z, &value, &derivative);
  if (gradient) {
    // d log φ / dx = (d log φ / dw)(dw/dz)(dz/dx), w = -z, dz/dx = L (x - x_j) / (‖x - x_j‖ s).
    if (distance > 0.0)
      *gradient = -derivative * (lipschitz / scale) * difference / distance;
    else
      *gradient = Eigen::VectorXd::Zero(x.size());
  }
  return value;
}

double LogPenalizedAcquisition(const GaussianProcess& gp, const Eigen::VectorXd& x,
                               const std::vector<PenalizedPoint>& batch, double lipschitz,
                               double best, const UpperConfidenceBound& acquisition,
                               Eigen::VectorXd* gradient) {
  Eigen::VectorXd mean_gradient, variance_gradient;
  const double mean = gp.Mean(x, gradient ? &mean_gradient : nullptr);
  const double variance = gp.Variance(x, gradient ? &variance_gradient : nullptr);
  const double std = std::sqrt(std::max(variance, 1e-18));
  // The softplus of the UCB in the GP's standardized units, so that its curvature does not
  // depend on the objective's units.
  const double scale = gp.target_std();
  const double ucb = (mean + acquisition.kappa * std - gp.target_mean()) / scale;
  double value = 0.0, derivative = 0.0;
  LogSoftplus(ucb, &value, &derivative);
  if (gradient)
    *gradient = (derivative / scale) *
                (mean_gradient + acquisition.kappa * variance_gradient / (2.0 * std));
  Eigen::VectorXd penalizer_gradient;
  for (const PenalizedPoint& point : batch) {
    value += LogPenalizer(x, point, lipschitz, best, gradient ? &penalizer_gradient : nullptr);
    if (gradient) *gradient += penalizer_gradient;
  }
  return value;
}

double EstimateLipschitz(const GaussianProcess& gp, const std::vector<Eigen::VectorXd>& points) {
  double largest = 0.0;
  Eigen::VectorXd gradient;
  for (const Eigen::VectorXd& x : points) {
    gp.Mean(x, &gradient);
    largest = std::max(largest, gradient.norm());
  }
  // A flat mean (all targets equal) would make every penalizer a step at M - μ.
  return std::max(largest, 1e-7);
}

}  // namespace ipsim::selector
