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

// std::round without its libm call (which the compiler does not inline without SSE4.1), for the
// disparity of every pixel: exact for |x| < 2^52, where x - trunc(x) is exact.
double RoundHalfAwayFromZero(double x) {
  const double a = std::abs(x);
  if (!(a < 0x1.0p52)) return x;  // Already integral, infinite or NaN.
  const double r = static_cast<double>(static_cast<std::int64_t>(a));
  // Added as a number, not taken as a branch: the fraction of a pixel's disparity is random, so
  // a branch would be mispredicted half of the time.
  return std::copysign(r + static_cast<double>(a - r >= 0.5), x);
}

// The input rows v - 1, v and v + 1 around the row being written, each padded with a NaN
// column on both sides. NaN reads as "no return", which the rules treat exactly as a pixel
// outside the image, so the loop needs no bounds checks; and the copies keep the noise-free
// neighbours while the image is overwritten in place.
class RowWindow {
 public:
  RowWindow(const std::vector<float>& depth, int width, int height)
      : depth_(depth),
        width_(width),
        height_(height),
        rows_(3 * (static_cast<size_t>(width) + 2), kNoReturn) {
    Load(1, 0);
    Load(2, 1);
  }

  // Before row v is overwritten: rotates the window so that it holds rows v - 1, v, v + 1.
  void Advance(int v) {
    if (v > 0) {
      std::copy(rows_.begin() + Offset(1), rows_.begin() + Offset(3), rows_.begin());
      Load(2, v + 1);
    }
  }

  // Row v + dv (dv in -1, 0, 1) of the window, indexable by u in [-1, width].
  const float* Row(int dv) const { return rows_.data() + Offset(1 + dv) + 1; }

 private:
  size_t Offset(int slot) const { return static_cast<size_t>(slot) * (width_ + 2); }

  void Load(int slot, int v) {
    float* row = rows_.data() + Offset(slot) + 1;
    if (v >= height_) {
      std::fill(row, row + width_, kNoReturn);
    } else {
      const float* source = depth_.data() + static_cast<size_t>(v) * width_;
      std::copy(source, source + width_, row);
    }
  }

  const std::vector<float>& depth_;
  int width_;
  int height_;
  std::vector<float> rows_;
};

}  // namespace

StructuredLightDepthNoise::StructuredLightDepthNoise(const DepthNoiseOptions& options)
    : options_(options) {
  const std::string error = common::ValidateFields(options);
  Require(error.empty(), error);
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
  const double steps = RoundHalfAwayFromZero(fb / z_m / options_.disparity_step_px);
  if (steps <= 0.0) return std::numeric_limits<double>::infinity();
  return fb / (steps * options_.disparity_step_px);
}

std::vector<float> StructuredLightDepthNoise::Apply(std::vector<float> depth_m,
                                                    const CameraIntrinsics& intrinsics,
                                                    std::uint64_t frame_index) const {
  if (intrinsics.width < 0 || intrinsics.height < 0 ||
      depth_m.size() != static_cast<size_t>(intrinsics.width) * intrinsics.height) {
    throw std::invalid_argument("StructuredLightDepthNoise::Apply: the image has " +
                                std::to_string(depth_m.size()) + " pixels, the intrinsics say " +
                                std::to_string(intrinsics.width) + " x " +
                                std::to_string(intrinsics.height));
  }
  if (!options_.enabled || depth_m.empty()) return depth_m;

  const DepthNoiseOptions& o = options_;
  const int width = intrinsics.width;
  const int height = intrinsics.height;
  const double threshold = o.edge_threshold_m;
  const double cos2_max_incidence =
      std::cos(o.max_incidence_angle_rad) * std::cos(o.max_incidence_angle_rad);
  const double fb = intrinsics.fx * o.baseline_m;
  const std::uint64_t frame_seed = world::DeriveSeed(o.seed, frame_index);
  // Per pixel, sigma^2 - step^2 / 12 without a division: step = z^2 step_per_z2.
  const double step_per_z2 = o.disparity_step_px / fb;
  // The reported depth of each disparity step count n, fb / (n step), within the working range,
  // NaN outside it: one table lookup per pixel instead of two divisions and two comparisons.
  // The entries are QuantizeDepth's expression, so the values are the same; n above the count
  // of the nearest depth in range is out of range, so the table ends there.
  const double steps_per_inverse_depth = fb / o.disparity_step_px;
  const auto max_steps = static_cast<std::int64_t>(
      std::min(RoundHalfAwayFromZero(steps_per_inverse_depth / o.min_range_m) + 1.0, 1e7));
  std::vector<float> depth_of_steps(static_cast<size_t>(std::max<std::int64_t>(max_steps, 0)) + 1,
                                    kNoReturn);
  for (std::int64_t n = 1; n <= max_steps; ++n) {
    const double z_n = fb / (static_cast<double>(n) * o.disparity_step_px);
    if (z_n >= o.min_range_m && z_n <= o.max_range_m) depth_of_steps[n] = static_cast<float>(z_n);
  }

  // The ray through pixel (u, v) is z (x_u, y_v, 1): per-column and per-row tables instead of
  // two divisions per neighbour.
  std::vector<double> x_u(static_cast<size_t>(width));
  std::vector<double> y_v(static_cast<size_t>(height));
  for (int u = 0; u < width; ++u) x_u[u] = (u - intrinsics.cx) / intrinsics.fx;
  for (int v = 0; v < height; ++v) y_v[v] = (v - intrinsics.cy) / intrinsics.fy;

  RowWindow window(depth_m, width, height);
  for (int v = 0; v < height; ++v) {
    window.Advance(v);
    const float* up = window.Row(-1);
    const float* mid = window.Row(0);
    const float* down = window.Row(1);
    float* out = depth_m.data() + static_cast<size_t>(v) * width;
    const double y = y_v[v];
    for (int u = 0; u < width; ++u) {
      const double z = mid[u];
      out[u] = kNoReturn;
      if (!std::isfinite(z) || z <= 0.0) continue;

      // A neighbour on the same surface: with a return and within the edge threshold (NaN,
      // "no return" and "outside", fails the comparison).
      const auto same = [&](float zn) { return std::abs(zn - z) <= threshold; };
      const double z_l = mid[u - 1], z_r = mid[u + 1], z_a = up[u], z_b = down[u];
      const bool left = same(mid[u - 1]), right = same(mid[u + 1]);
      const bool above = same(up[u]), below = same(down[u]);

      // Grazing incidence, from the normal of the surface through the pixel's neighbours:
      // tangents by central differences where both neighbours are on the surface, one-sided
      // where one is; the test |n.r| < cos(max) |n| |r| squared, with r the pixel's ray
      // direction (the depth z scales r and cancels).
      if ((left || right) && (above || below)) {
        const Eigen::Vector3d p(z * x_u[u], z * y, z);
        const Eigen::Vector3d p_r = right ? Eigen::Vector3d(z_r * x_u[u + 1], z_r * y, z_r) : p;
        const Eigen::Vector3d p_l = left ? Eigen::Vector3d(z_l * x_u[u - 1], z_l * y, z_l) : p;
        const Eigen::Vector3d p_b =
            below ? Eigen::Vector3d(z_b * x_u[u], z_b * y_v[v + 1], z_b) : p;
        const Eigen::Vector3d p_a =
            above ? Eigen::Vector3d(z_a * x_u[u], z_a * y_v[v - 1], z_a) : p;
        const Eigen::Vector3d normal = (p_r - p_l).cross(p_b - p_a);
        const Eigen::Vector3d ray(x_u[u], y, 1.0);
        const double n_dot_r = normal.dot(ray);
        if (n_dot_r * n_dot_r < cos2_max_incidence * normal.squaredNorm() * ray.squaredNorm())
          continue;
      }

      // The pixel's own stream: its draws do not depend on any other pixel.
      world::SplitMix64 rng(world::DeriveSeed(frame_seed, static_cast<size_t>(v) * width + u));
      const double edge_draw = rng.Uniform01();
      // Near a discontinuity: an 8-neighbour with a return further than the threshold away.
      // Tested for every pixel, without branches, so that the one branch left is rarely taken.
      bool near_edge = false;
      for (const float* row : {up, mid, down}) {
        for (int du = -1; du <= 1; ++du) {
          const double dz = std::abs(row[u + du] - z);
          near_edge |= dz > threshold && dz <= std::numeric_limits<double>::max();
        }
      }
      if (near_edge && edge_draw < o.edge_drop_probability) continue;

      // The published sigma already contains the quantization scatter (uniform, variance
      // step^2 / 12); only the remainder is drawn as Gaussian disparity noise.
      const double sigma = AxialSigma(z);
      const double step = z * z * step_per_z2;
      const double gaussian_variance = std::max(0.0, sigma * sigma - step * step * (1.0 / 12.0));
      const double z_noisy = z + std::sqrt(gaussian_variance) * world::ZigguratNormal(rng);
      if (!(z_noisy > 0.0)) continue;

      // QuantizeDepth(z_noisy) and the range test, through the table.
      const double steps = RoundHalfAwayFromZero(steps_per_inverse_depth / z_noisy);
      if (steps >= 1.0 && steps <= static_cast<double>(max_steps))
        out[u] = depth_of_steps[static_cast<size_t>(steps)];
    }
  }
  return depth_m;
}

}  // namespace ipsim::sensors
