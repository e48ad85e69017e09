#pragma once

/// @file
/// Gaussian-process regression over the action parameters, the model of batch Bayesian
/// optimization: a squared-exponential kernel with a length scale per parameter, its
/// hyperparameters chosen by the marginal likelihood, and the posterior's mean and variance with
/// their gradients.

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace ipsim::selector {

/// The kernel's hyperparameters, as logarithms (the fit moves them freely).
struct GpHyperparameters {
  Eigen::VectorXd log_length_scales;  ///< One per input dimension.
  double log_signal_std = 0.0;        ///< Of the standardized targets.
  double log_noise_std = -2.0;        ///< Of the standardized targets.
};

/// Parameters of GaussianProcess::Fit().
struct GpFitOptions {
  double initial_length_scale = 0.2;
  /// Bounds of the fitted hyperparameters (not logarithms).
  double min_length_scale = 0.02, max_length_scale = 5.0;
  double min_signal_std = 0.05, max_signal_std = 10.0;
  double min_noise_std = 1e-3, max_noise_std = 0.3;
  int iterations = 60;  ///< Gradient-ascent steps on the log marginal likelihood.
};

/// A Gaussian process fitted to (x_i, y_i). Targets are standardized (their mean subtracted,
/// divided by their standard deviation); Mean() and Variance() answer in the targets' units.
class GaussianProcess {
 public:
  /// Fits the hyperparameters by gradient ascent on the log marginal likelihood (from the
  /// initial length scale, unit signal and 0.1 noise, within the bounds) and conditions on the
  /// data. Throws std::invalid_argument for no data, rows of different sizes or non-finite values.
  static GaussianProcess Fit(const std::vector<Eigen::VectorXd>& x, const std::vector<double>& y,
                             const GpFitOptions& options = {});

  /// Conditions on the data with the given hyperparameters (no fit).
  GaussianProcess(const std::vector<Eigen::VectorXd>& x, const std::vector<double>& y,
                  const GpHyperparameters& hyperparameters);

  /// The posterior mean at x and, if `gradient` is set, its gradient in x.
  double Mean(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr) const;
  /// The posterior variance of f(x) (no noise) and, if `gradient` is set, its gradient in x.
  double Variance(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr) const;

  /// log p(y | X, θ) of the standardized targets.
  double LogMarginalLikelihood() const { return log_marginal_likelihood_; }
  /// Its gradient in the hyperparameters' logarithms: length scales, signal, noise.
  Eigen::VectorXd LogMarginalLikelihoodGradient() const;

  const GpHyperparameters& hyperparameters() const { return theta_; }
  int dimension() const { return static_cast<int>(theta_.log_length_scales.size()); }
  int size() const { return static_cast<int>(x_.cols()); }
  double target_mean() const { return y_mean_; }
  double target_std() const { return y_std_; }

 private:
  Eigen::VectorXd KernelVector(const Eigen::VectorXd& x) const;

  Eigen::MatrixXd x_;  // One column per sample.
  Eigen::VectorXd y_;  // Standardized.
  double y_mean_ = 0.0, y_std_ = 1.0;
  GpHyperparameters theta_;
  Eigen::VectorXd inverse_squared_scales_;
  double signal_variance_ = 1.0;
  Eigen::LLT<Eigen::MatrixXd> cholesky_;
  Eigen::VectorXd alpha_;  // K^-1 y.
  double log_marginal_likelihood_ = 0.0;
};

}  // namespace ipsim::selector
