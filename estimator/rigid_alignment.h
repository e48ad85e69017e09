#pragma once

/// @file
/// Least-squares rigid alignment of point sets (Kabsch / Umeyama without scale), the hypothesis
/// generator of the rigid-body level's RANSAC segmentation.

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ipsim::estimator {

/// The rigid transform X_AB minimizing sum_i |p_A[i] - X_AB p_B[i]|² (Umeyama, "Least-squares
/// estimation of transformation parameters between two point patterns", PAMI 1991, with the scale
/// fixed to one and the reflection case corrected). Returns nullopt if the sets differ in size,
/// hold fewer than 3 points, or are degenerate (all points nearly on one line, so the rotation
/// about that line is unobservable): the second singular value of the centred cross-covariance
/// must exceed `min_spread_m2` (metres², per point).
std::optional<Eigen::Isometry3d> AlignPoints(const std::vector<Eigen::Vector3d>& p_A,
                                             const std::vector<Eigen::Vector3d>& p_B,
                                             double min_spread_m2 = 1e-8);

}  // namespace ipsim::estimator
