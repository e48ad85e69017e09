#include "estimator/entropy.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace ipsim::estimator {

double CategoricalEntropy(std::span<const double> p) {
  double h = 0.0;
  for (double pi : p)
    if (pi > 0) h -= pi * std::log(pi);
  return h;
}

double GaussianEntropy(const Eigen::MatrixXd& covariance) {
  const int n = static_cast<int>(covariance.rows());
  if (n == 0) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(
      0.5 * (covariance + covariance.transpose()), Eigen::EigenvaluesOnly);
  double log_det = 0.0;
  for (int i = 0; i < n; ++i) log_det += std::log(std::max(eig.eigenvalues()(i), 1e-300));
  return 0.5 * (n * (1.0 + std::log(2.0 * M_PI)) + log_det);
}

}  // namespace ipsim::estimator
