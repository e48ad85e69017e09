#include "estimator/surface_alignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace ipsim::estimator {

namespace {

/// A feature with a depth and the body it supports (or -1), at its pixel.
struct PlacedFeature {
  const TrackedFeature* feature;
  int body;
};

}  // namespace

SurfaceAlignment::SurfaceAlignment(const common::CameraIntrinsics& camera,
                                   SurfaceAlignmentOptions options,
                                   const RigidBodyTrackerOptions& noise)
    : camera_(camera), options_(options), noise_(noise) {
  if (const std::string error = common::ValidateFields(options_); !error.empty())
    throw std::invalid_argument("SurfaceAlignment: " + error);
}

void SurfaceAlignment::SetFrame(const common::RgbdFrame& frame,
                                const std::vector<std::uint8_t>* ignore) {
  depth_m_ = frame.depth_m;
  if (ignore != nullptr && ignore->size() == depth_m_.size())
    ignore_ = *ignore;
  else
    ignore_.assign(depth_m_.size(), 0);
}

bool SurfaceAlignment::DepthPoint(int u, int v, Eigen::Vector3d* q_C) const {
  if (u < 0 || v < 0 || u >= camera_.width || v >= camera_.height) return false;
  const size_t i = static_cast<size_t>(v) * camera_.width + u;
  if (i >= depth_m_.size() || ignore_[i] != 0) return false;
  const double z = depth_m_[i];
  if (!std::isfinite(z) || z <= 0.0) return false;
  *q_C = Eigen::Vector3d((u - camera_.cx) * z / camera_.fx, (v - camera_.cy) * z / camera_.fy, z);
  return true;
}

double SurfaceAlignment::Sigma(double z) const { return AxialDepthSigma(noise_, z); }

int SurfaceAlignment::SurfacePoints(int body_id) const {
  const auto it = surfaces_.find(body_id);
  return it == surfaces_.end() ? 0 : static_cast<int>(it->second.size());
}

void SurfaceAlignment::TakeSurfaces(const RigidBodyTracker& bodies,
                                    const std::vector<TrackedFeature>& features) {
  if (!options_.enabled || depth_m_.empty()) return;
  std::vector<PlacedFeature> placed;
  for (const TrackedFeature& f : features)
    if (f.has_depth && f.p_CF.allFinite()) placed.push_back({&f, bodies.BodyOfFeature(f.id)});
  const int radius =
      std::max(1, static_cast<int>(std::lround(options_.window_radius_px * camera_.width / 640.0)));
  const int stride = options_.pixel_stride;
  for (const RigidBodyEstimate& body : bodies.bodies()) {
    if (body.id == 0 || surfaces_.count(body.id) || bodies.Merged(body.id) ||
        static_cast<int>(body.feature_ids.size()) < options_.min_features)
      continue;
    const std::set<int> own(body.feature_ids.begin(), body.feature_ids.end());
    std::set<size_t> taken;
    std::vector<SurfacePoint> points_C;  // In C for now.
    for (const PlacedFeature& p : placed) {
      if (!own.count(p.feature->id)) continue;
      const TrackedFeature& f = *p.feature;
      const int u0 = static_cast<int>(std::lround(f.pixel.x()));
      const int v0 = static_cast<int>(std::lround(f.pixel.y()));
      std::vector<std::pair<size_t, Eigen::Vector3d>> window;
      for (int dv = -radius; dv <= radius; dv += stride) {
        for (int du = -radius; du <= radius; du += stride) {
          Eigen::Vector3d q;
          if (!DepthPoint(u0 + du, v0 + dv, &q)) continue;
          if (std::abs(q.z() - f.p_CF.z()) > options_.depth_tolerance_m) continue;
          // The pixel is the body's only if no feature off it (on another body, or not yet
          // placed) lies nearer in the image: a window at the part's edge reaches onto the
          // cabinet beside it.
          const Eigen::Vector2d pixel(u0 + du, v0 + dv);
          double nearest_own = std::numeric_limits<double>::infinity();
          double nearest_other = nearest_own;
          for (const PlacedFeature& o : placed) {
            const double d = (o.feature->pixel.cast<double>() - pixel).squaredNorm();
            double& nearest = o.body == body.id ? nearest_own : nearest_other;
            nearest = std::min(nearest, d);
          }
          if (nearest_other < nearest_own) continue;
          window.emplace_back(static_cast<size_t>(v0 + dv) * camera_.width + (u0 + du), q);
        }
      }
      if (window.size() < 6) continue;
      Eigen::Vector3d normal;
      if (f.has_normal) {
        normal = f.n_CF;
      } else {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& [index, q] : window) mean += q;
        mean /= static_cast<double>(window.size());
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        for (const auto& [index, q] : window) scatter += (q - mean) * (q - mean).transpose();
        normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
      }
      if (normal.dot(f.p_CF) > 0.0) normal = -normal;  // Towards the camera.
      for (const auto& [index, q] : window)
        if (taken.insert(index).second) points_C.push_back({q, normal});
    }
    if (static_cast<int>(points_C.size()) < options_.min_points) continue;
    const Eigen::Isometry3d X_BC = body.X_CB.inverse();
    std::vector<SurfacePoint> surface;
    const size_t n = points_C.size(), kept = std::min(n, static_cast<size_t>(options_.max_points));
    for (size_t k = 0; k < kept; ++k) {
      const SurfacePoint& p = points_C[k * n / kept];
      surface.push_back({X_BC * p.p_B, X_BC.linear() * p.n_B});
    }
    surfaces_.emplace(body.id, std::move(surface));
  }
}

void SurfaceAlignment::Accumulate(int body_id, const Eigen::Isometry3d& X_CB, const Stage& stage,
                                  Matrix6d* A, Vector6d* g) const {
  if (!options_.enabled) return;
  const auto it = surfaces_.find(body_id);
  if (it == surfaces_.end()) return;
  const Eigen::Matrix3d& R_CB = X_CB.linear();
  for (const SurfacePoint& point : it->second) {
    const Eigen::Vector3d p_C = X_CB * point.p_B;
    if (!(p_C.z() > camera_.near)) continue;
    const Eigen::Vector3d n_C = R_CB * point.n_B;
    if (n_C.dot(p_C) >= 0.0) continue;  // Turned away: the camera sees its back.
    const Eigen::Vector2d uv = camera_.Project(p_C);
    Eigen::Vector3d q_C;
    if (!DepthPoint(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())),
                    &q_C))
      continue;
    const double r = n_C.dot(q_C - p_C);
    const double sigma = Sigma(p_C.z());
    double w;
    if (stage.gated) {
      w = std::abs(r) <= stage.gate_sigma * sigma ? 1.0 : 0.0;
    } else {
      const double c = std::max(noise_.inlier_threshold_m, noise_.threshold_axial_sigmas * sigma);
      w = 1.0 / (1.0 + r * r / (c * c));
    }
    if (w == 0.0) continue;
    const double information = w / std::pow(options_.sigma_scale * sigma, 2);
    Vector6d J;
    J << point.p_B.cross(point.n_B), point.n_B;
    A->noalias() += information * J * J.transpose();
    g->noalias() += information * r * J;
  }
}

}  // namespace ipsim::estimator
