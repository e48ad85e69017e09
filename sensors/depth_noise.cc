#include "sensors/depth_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "world/random.h"

namespace ipsim::sensors {
namespace {

constexpr float kNoReturn = std::numeric_limits<float>::quiet_NaN();

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("DepthNoiseOptions: " + what);
}

// Read-only view of the input image with the geometry queries that the drop rules need.
class DepthView {
 public:
  DepthView(const std::vector<float>& depth, const CameraIntrinsics& k) : depth_(depth), k_(k) {}

  float at(int u, int v) const { return depth_[static_cast<size_t>(v) * k_.width + u]; }
  bool inside(int u, int v) const { return u >= 0 && v >= 0 && u < k_.width && v < k_.height; }

  // The back-projected point of pixel (u, v) at depth z, camera frame.
  Eigen::Vector3d Point(int u, int v, double z) const {
    return {z * (u - k_.cx) / k_.fx, z * (v - k_.cy) / k_.fy, z};
  }

  // Whether (u, v) is a usable neighbour of a pixel at depth z: inside, with a return, and on the
  // same surface (no discontinuity between them).
  bool SameSurface(int u, int v, double z, double edge_threshold) const {
    if (!inside(u, v)) return false;
    const float zn = at(u, v);
    return std::isfinite(zn) && std::abs(zn - z) <= edge_threshold;
  }

  // A tangent of the surface at (u, v) along pixel direction (du, dv): central difference where
  // both neighbours are on the same surface, one-sided where one is; false where none is.
  bool Tangent(int u, int v, int du, int dv, double edge_threshold, Eigen::Vector3d* t) const {
    const double z = at(u, v);
    const bool plus = SameSurface(u + du, v + dv, z, edge_threshold);
    const bool minus = SameSurface(u - du, v - dv, z, edge_threshold);
    if (!plus && !minus) return false;
    const Eigen::Vector3d p_plus =
        plus ? Point(u + du, v + dv, at(u + du, v + dv)) : Point(u, v, z);
    const Eigen::Vector3d p_minus =
        minus ? Point(u - du, v - dv, at(u - du, v - dv)) : Point(u, v, z);
    *t = p_plus - p_minus;
    return true;
  }

  // Whether an 8-neighbour with a return lies more than edge_threshold away in depth.
  bool NearDiscontinuity(int u, int v, double edge_threshold) const {
    const double z = at(u, v);
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        if ((du != 0 || dv != 0) && inside(u + du, v + dv)) {
          const float zn = at(u + du, v + dv);
          if (std::isfinite(zn) && std::abs(zn - z) > edge_threshold) return true;
        }
      }
    }
    return false;
  }

 private:
  const std::vector<float>& depth_;
  const CameraIntrinsics& k_;
};

}  // namespace

StructuredLightDepthNoise::StructuredLightDepthNoise(const DepthNoiseOptions& options)
    : options_(options) {
  Require(options.sigma_a_m >= 0.0 && options.sigma_b_per_m >= 0.0,
          "sigma_a_m and sigma_b_per_m must be >= 0");
  Require(options.baseline_m > 0.0, "baseline_m must be > 0");
  Require(options.disparity_step_px > 0.0, "disparity_step_px must be > 0");
  Require(options.min_range_m >= 0.0 && options.min_range_m < options.max_range_m,
          "need 0 <= min_range_m < max_range_m");
  Require(options.max_incidence_angle_rad > 0.0, "max_incidence_angle_rad must be > 0");
  Require(options.edge_threshold_m > 0.0, "edge_threshold_m must be > 0");
  Require(options.edge_drop_probability >= 0.0 && options.edge_drop_probability <= 1.0,
          "edge_drop_probability must be in [0, 1]");
}

double StructuredLightDepthNoise::AxialSigma(double z_m) const {
  const double dz = z_m - options_.sigma_z0_m;
  return options_.sigma_a_m + options_.sigma_b_per_m * dz * dz;
}

double StructuredLightDepthNoise::QuantizationStep(double z_m, double fx_px) const {
  return z_m * z_m * options_.disparity_step_px / (fx_px * options_.baseline_m);
}

double StructuredLightDepthNoise::QuantizeDepth(double z_m, double fx_px) const {
  const double fb = fx_px * options_.baseline_m;
  const double steps = std::round(fb / z_m / options_.disparity_step_px);
  if (steps <= 0.0) return std::numeric_limits<double>::infinity();
  return fb / (steps * options_.disparity_step_px);
}

std::vector<float> StructuredLightDepthNoise::Apply(const std::vector<float>& depth_m,
                                                    const CameraIntrinsics& intrinsics,
                                                    std::uint64_t frame_index) const {
  if (intrinsics.width < 0 || intrinsics.height < 0 ||
      depth_m.size() != static_cast<size_t>(intrinsics.width) * intrinsics.height) {
    throw std::invalid_argument("StructuredLightDepthNoise::Apply: the image has " +
                                std::to_string(depth_m.size()) + " pixels, the intrinsics say " +
                                std::to_string(intrinsics.width) + " x " +
                                std::to_string(intrinsics.height));
  }
  if (!options_.enabled) return depth_m;

  const DepthNoiseOptions& o = options_;
  const DepthView view(depth_m, intrinsics);
  const double cos_max_incidence = std::cos(o.max_incidence_angle_rad);
  const std::uint64_t frame_seed = world::DeriveSeed(o.seed, frame_index);
  std::vector<float> out(depth_m.size(), kNoReturn);

  for (int v = 0; v < intrinsics.height; ++v) {
    for (int u = 0; u < intrinsics.width; ++u) {
      const size_t index = static_cast<size_t>(v) * intrinsics.width + u;
      const double z = depth_m[index];
      if (!std::isfinite(z) || z <= 0.0) continue;

      // Grazing incidence, from the normal of the surface through the pixel's neighbours.
      Eigen::Vector3d t_u, t_v;
      if (view.Tangent(u, v, 1, 0, o.edge_threshold_m, &t_u) &&
          view.Tangent(u, v, 0, 1, o.edge_threshold_m, &t_v)) {
        const Eigen::Vector3d normal = t_u.cross(t_v);
        const Eigen::Vector3d ray = view.Point(u, v, z);
        const double norms = normal.norm() * ray.norm();
        if (norms > 0.0 && std::abs(normal.dot(ray)) < cos_max_incidence * norms) continue;
      }

      // The pixel's own stream: its draws do not depend on any other pixel.
      world::SplitMix64 rng(world::DeriveSeed(frame_seed, index));
      const double edge_draw = rng.Uniform01();
      if (view.NearDiscontinuity(u, v, o.edge_threshold_m) && edge_draw < o.edge_drop_probability) {
        continue;
      }

      // The published sigma already contains the quantization scatter (uniform, variance
      // step^2 / 12); only the remainder is drawn as Gaussian disparity noise.
      const double sigma = AxialSigma(z);
      const double step = QuantizationStep(z, intrinsics.fx);
      const double gaussian_variance = std::max(0.0, sigma * sigma - step * step / 12.0);
      const double z_noisy = z + std::sqrt(gaussian_variance) * world::StandardNormal(rng);
      if (!(z_noisy > 0.0)) continue;

      const double z_measured = QuantizeDepth(z_noisy, intrinsics.fx);
      if (z_measured < o.min_range_m || z_measured > o.max_range_m) continue;
      out[index] = static_cast<float>(z_measured);
    }
  }
  return out;
}

}  // namespace ipsim::sensors
