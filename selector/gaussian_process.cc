#include "selector/gaussian_process.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ipsim::selector {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;

/// The hyperparameters as one vector (length scales, signal, noise) and back.
Eigen::VectorXd Pack(const GpHyperparameters& theta) {
  const int d = static_cast<int>(theta.log_length_scales.size());
  Eigen::VectorXd v(d + 2);
  v << theta.log_length_scales, theta.log_signal_std, theta.log_noise_std;
  return v;
}
GpHyperparameters Unpack(const Eigen::VectorXd& v) {
  GpHyperparameters theta;
  const int d = static_cast<int>(v.size()) - 2;
  theta.log_length_scales = v.head(d);
  theta.log_signal_std = v[d];
  theta.log_noise_std = v[d + 1];
  return theta;
}

}  // namespace

GaussianProcess::GaussianProcess(const std::vector<Eigen::VectorXd>& x,
                                 const std::vector<double>& y,
                                 const GpHyperparameters& hyperparameters)
    : theta_(hyperparameters) {
  if (x.empty() || x.size() != y.size())
    throw std::invalid_argument("gaussian process: needs as many targets as inputs, at least one");
  const int d = static_cast<int>(x.front().size());
  if (theta_.log_length_scales.size() != d)
    throw std::invalid_argument("gaussian process: one length scale per input dimension");
  x_.resize(d, static_cast<int>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    if (x[i].size() != d || !x[i].allFinite() || !std::isfinite(y[i]))
      throw std::invalid_argument("gaussian process: inputs of one size and finite values only");
    x_.col(static_cast<int>(i)) = x[i];
  }
  const int n = static_cast<int>(y.size());
  y_ = Eigen::Map<const Eigen::VectorXd>(y.data(), n);
  y_mean_ = y_.mean();
  const double variance = n > 1 ? (y_.array() - y_mean_).square().sum() / (n - 1) : 0.0;
  y_std_ = variance > 1e-24 ? std::sqrt(variance) : 1.0;
  y_ = (y_.array() - y_mean_) / y_std_;

  inverse_squared_scales_ = (-2.0 * theta_.log_length_scales.array()).exp();
  signal_variance_ = std::exp(2.0 * theta_.log_signal_std);
  const double noise_variance = std::exp(2.0 * theta_.log_noise_std);
  Eigen::MatrixXd K(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) {
      const double r2 =
          ((x_.col(i) - x_.col(j)).array().square() * inverse_squared_scales_.array()).sum();
      K(i, j) = K(j, i) = signal_variance_ * std::exp(-0.5 * r2);
    }
  K.diagonal().array() += noise_variance + 1e-10 * signal_variance_;
  cholesky_.compute(K);
  alpha_ = cholesky_.solve(y_);
  const Eigen::MatrixXd& L = cholesky_.matrixLLT();
  log_marginal_likelihood_ =
      -0.5 * y_.dot(alpha_) - L.diagonal().array().log().sum() - 0.5 * n * kLog2Pi;
}

Eigen::VectorXd GaussianProcess::LogMarginalLikelihoodGradient() const {
  const int n = size(), d = dimension();
  // d log p / d θ = ½ tr((α αᵀ - K⁻¹) ∂K/∂θ).
  const Eigen::MatrixXd W =
      alpha_ * alpha_.transpose() - cholesky_.solve(Eigen::MatrixXd::Identity(n, n));
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(d + 2);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Eigen::ArrayXd squared = (x_.col(i) - x_.col(j)).array().square();
      const double k =
          signal_variance_ * std::exp(-0.5 * (squared * inverse_squared_scales_.array()).sum());
      const double w = 0.5 * W(i, j);
      // ∂k/∂ log l_m = k (x_m - x'_m)² / l_m²; ∂k/∂ log s = 2 k.
      gradient.head(d).array() += w * k * squared * inverse_squared_scales_.array();
      gradient[d] += w * 2.0 * k;
    }
  gradient[d + 1] = W.trace() * std::exp(2.0 * theta_.log_noise_std);
  return gradient;
}

GaussianProcess GaussianProcess::Fit(const std::vector<Eigen::VectorXd>& x,
                                     const std::vector<double>& y, const GpFitOptions& options) {
  if (x.empty()) throw std::invalid_argument("gaussian process: no data to fit");
  const int d = static_cast<int>(x.front().size());
  GpHyperparameters theta;
  theta.log_length_scales = Eigen::VectorXd::Constant(d, std::log(options.initial_length_scale));
  theta.log_signal_std = 0.0;
  theta.log_noise_std = std::log(0.1);
  Eigen::VectorXd lower(d + 2), upper(d + 2);
  lower << Eigen::VectorXd::Constant(d, std::log(options.min_length_scale)),
      std::log(options.min_signal_std), std::log(options.min_noise_std);
  upper << Eigen::VectorXd::Constant(d, std::log(options.max_length_scale)),
      std::log(options.max_signal_std), std::log(options.max_noise_std);

  GaussianProcess best(x, y, theta);
  if (x.size() < 3) return best;
  // Gradient ascent in the logarithms with a step that grows after a success and halves after a
  // failure: deterministic and enough for a handful of hyperparameters.
  double step = 0.1;
  Eigen::VectorXd v = Pack(theta);
  Eigen::VectorXd gradient = best.LogMarginalLikelihoodGradient();
  for (int iteration = 0; iteration < options.iterations && step > 1e-4; ++iteration) {
    const double norm = gradient.norm();
    if (!(norm > 1e-9)) break;
    const Eigen::VectorXd candidate = (v + step * gradient / norm).cwiseMax(lower).cwiseMin(upper);
    GaussianProcess trial(x, y, Unpack(candidate));
    if (std::isfinite(trial.LogMarginalLikelihood()) &&
        trial.LogMarginalLikelihood() > best.LogMarginalLikelihood()) {
      v = candidate;
      best = std::move(trial);
      gradient = best.LogMarginalLikelihoodGradient();
      step *= 1.5;
    } else {
      step *= 0.5;
    }
  }
  return best;
}

Eigen::VectorXd GaussianProcess::KernelVector(const Eigen::VectorXd& x) const {
  const int n = size();
  Eigen::VectorXd k(n);
  for (int i = 0; i < n; ++i)
    k[i] =
        signal_variance_ *
        std::exp(-0.5 * ((x_.col(i) - x).array().square() * inverse_squared_scales_.array()).sum());
  return k;
}

double GaussianProcess::Mean(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  const Eigen::VectorXd k = KernelVector(x);
  if (gradient) {
    // ∇k(x, x_i) = -k(x, x_i) (x - x_i) / l².
    Eigen::VectorXd g = Eigen::VectorXd::Zero(dimension());
    for (int i = 0; i < size(); ++i) g -= alpha_[i] * k[i] * (x - x_.col(i));
    *gradient = y_std_ * g.cwiseProduct(inverse_squared_scales_);
  }
  return y_mean_ + y_std_ * k.dot(alpha_);
}

double GaussianProcess::Variance(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  const Eigen::VectorXd k = KernelVector(x);
  const Eigen::VectorXd v = cholesky_.solve(k);
  const double variance = std::max(signal_variance_ - k.dot(v), 0.0);
  if (gradient) {
    // ∇σ² = -2 (∇k)ᵀ K⁻¹ k.
    Eigen::VectorXd g = Eigen::VectorXd::Zero(dimension());
    for (int i = 0; i < size(); ++i) g -= v[i] * k[i] * (x - x_.col(i));
    *gradient = -2.0 * y_std_ * y_std_ * g.cwiseProduct(inverse_squared_scales_);
  }
  return y_std_ * y_std_ * variance;
}

}  // namespace ipsim::selector
