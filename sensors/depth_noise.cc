#include "sensors/depth_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "common/random.h"

namespace ipsim::sensors {
namespace {

constexpr float kNoReturn = std::numeric_limits<float>::quiet_NaN();
constexpr float kMaxFloat = std::numeric_limits<float>::max();

// A bound on |common::ZigguratNormal|: its layers end at R = 3.44, and its tail draw R - log(U) / R
// with U >= 2^-53 stays below 3.44 + 36.8 / 3.44 = 14.1.
constexpr double kMaxAbsNormal = 15.0;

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

// The per-frame working memory of Apply(), kept per thread so that a frame allocates nothing
// once the first frame of a size has been applied (Apply() is const and may be called from
// several threads; each has its own).
struct Workspace {
  // Rows v - 1, v and v + 1 of the noise-free input around the row being written, each padded
  // with a NaN column on both sides. NaN reads as "no return", which the rules treat exactly as a
  // pixel outside the image, so the pixel loop needs no bounds checks; and the copies keep the
  // noise-free neighbours while the image is overwritten in place.
  std::vector<float> rows;
  // Per column and per row: the ray through pixel (u, v) is z (x_u, y_v, 1).
  std::vector<double> x_u, y_v;
  // The reported depth of each disparity step count, see Apply().
  std::vector<float> depth_of_steps;
  // Per pixel of the row being written: its stream's seed and Gaussian draw.
  std::vector<std::uint64_t> stream_seed;
  std::vector<double> normal;
};

Workspace& ThreadWorkspace() {
  thread_local Workspace workspace;
  return workspace;
}

// What Apply() does first to pixels begin..end - 1 of a row (depth[u] the noise-free depth,
// normal[u] the pixel's Gaussian draw): out[u] = the reported depth of the noisy depth, NaN if
// outside the working range (the rules on the geometry come after).
struct NoiseAndQuantization {
  double sigma_a, sigma_b, sigma_z0;  // AxialSigma().
  double step_per_z2;                 // The depth step at z is z^2 step_per_z2.
  double steps_per_inverse_depth;     // The disparity in steps at z is this / z.
  double steps_limit;                 // Disparities here and above are beyond the table.
  const float* depth_of_steps;        // The reported depth of each step count (NaN: none).
};

void ReportNoisyDepths(const NoiseAndQuantization& q, const float* depth, const double* normal,
                       int begin, int end, float* out) {
  int u = begin;
#if defined(__SSE2__)
  // Two pixels at a time with SSE2 (part of x86-64 itself, no -march needed): the same IEEE
  // operations in the same order as the scalar loop below, so the same bits; the divisions and
  // square roots, which dominate, take half the instructions.
  const __m128d sigma_a = _mm_set1_pd(q.sigma_a), sigma_b = _mm_set1_pd(q.sigma_b);
  const __m128d sigma_z0 = _mm_set1_pd(q.sigma_z0), step_per_z2 = _mm_set1_pd(q.step_per_z2);
  const __m128d twelfth = _mm_set1_pd(1.0 / 12.0), zero = _mm_setzero_pd();
  const __m128d steps_per_inverse_depth = _mm_set1_pd(q.steps_per_inverse_depth);
  const __m128d steps_limit = _mm_set1_pd(q.steps_limit), half = _mm_set1_pd(0.5);
  for (; u + 2 <= end; u += 2) {
    const __m128d z = _mm_cvtps_pd(
        _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(depth + u))));
    const __m128d dz0 = _mm_sub_pd(z, sigma_z0);
    const __m128d sigma = _mm_add_pd(sigma_a, _mm_mul_pd(_mm_mul_pd(sigma_b, dz0), dz0));
    const __m128d step = _mm_mul_pd(_mm_mul_pd(z, z), step_per_z2);
    // max_pd(x, 0) is std::max(0.0, x), NaN included (both give the second operand).
    const __m128d gaussian_variance = _mm_max_pd(
        _mm_sub_pd(_mm_mul_pd(sigma, sigma), _mm_mul_pd(_mm_mul_pd(step, step), twelfth)), zero);
    const __m128d z_noisy =
        _mm_add_pd(z, _mm_mul_pd(_mm_sqrt_pd(gaussian_variance), _mm_loadu_pd(normal + u)));
    const __m128d disparity = _mm_div_pd(steps_per_inverse_depth, z_noisy);
    const __m128d in_table = _mm_and_pd(
        _mm_and_pd(_mm_cmpgt_pd(z_noisy, zero), _mm_cmplt_pd(disparity, steps_limit)), disparity);
    const __m128i whole = _mm_cvttpd_epi32(in_table);
    const __m128d round_up = _mm_cmpge_pd(_mm_sub_pd(in_table, _mm_cvtepi32_pd(whole)), half);
    // The two 64-bit masks (all ones: -1) as two 32-bit integers, subtracted: + 1 where set.
    const __m128i steps = _mm_sub_epi32(
        whole, _mm_shuffle_epi32(_mm_castpd_si128(round_up), _MM_SHUFFLE(2, 0, 2, 0)));
    out[u] = q.depth_of_steps[_mm_cvtsi128_si32(steps)];
    out[u + 1] = q.depth_of_steps[_mm_cvtsi128_si32(_mm_srli_si128(steps, 4))];
  }
#endif
  for (; u < end; ++u) {
    const double z = depth[u];
    // The published sigma already contains the quantization scatter (uniform, variance
    // step^2 / 12); only the remainder is drawn as Gaussian disparity noise.
    const double dz0 = z - q.sigma_z0;
    const double sigma = q.sigma_a + q.sigma_b * dz0 * dz0;
    const double step = z * z * q.step_per_z2;
    const double gaussian_variance = std::max(0.0, sigma * sigma - step * step * (1.0 / 12.0));
    const double z_noisy = z + std::sqrt(gaussian_variance) * normal[u];
    // QuantizeDepth(z_noisy) and the range test through the table: the disparity in steps,
    // rounded half away from zero (it is positive here), is the index; a depth not above 0 and
    // a disparity beyond the table give index 0, NaN. The comparisons are taken as numbers, not
    // branches: the rounding is random, and so is the range test near the ends of the range.
    // (Added as a double, or by a select, the rounding's comparison compiles to a branch.)
    const double disparity = q.steps_per_inverse_depth / z_noisy;
    const double in_table = ((z_noisy > 0.0) & (disparity < q.steps_limit)) ? disparity : 0.0;
    const auto whole = static_cast<std::int32_t>(in_table);
    out[u] = q.depth_of_steps[whole + static_cast<std::int32_t>(in_table - whole >= 0.5)];
  }
}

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
                                                    const common::CameraIntrinsics& intrinsics,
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
  const std::uint64_t frame_seed = common::DeriveSeed(o.seed, frame_index);
  // Per pixel, sigma^2 - step^2 / 12 without a division: step = z^2 step_per_z2.
  const double step_per_z2 = o.disparity_step_px / fb;
  // The reported depth of each disparity step count n, fb / (n step), within the working range,
  // NaN outside it: one table lookup per pixel instead of two divisions and two comparisons.
  // The entries are QuantizeDepth's expression, so the values are the same; n above the count
  // of the nearest depth in range is out of range, so the table ends there.
  const double steps_per_inverse_depth = fb / o.disparity_step_px;
  const auto max_steps = static_cast<std::int64_t>(
      std::min(RoundHalfAwayFromZero(steps_per_inverse_depth / o.min_range_m) + 1.0, 1e7));
  Workspace& w = ThreadWorkspace();
  // Entry 0 (a disparity of no steps, or a dropped pixel) and entry max_steps + 1 (what a
  // disparity just below the table's end rounds up to) are NaN too, so that the pixel loop can
  // look up every pixel without a range test.
  w.depth_of_steps.assign(static_cast<size_t>(std::max<std::int64_t>(max_steps, 0)) + 2, kNoReturn);
  for (std::int64_t n = 1; n <= max_steps; ++n) {
    const double z_n = fb / (static_cast<double>(n) * o.disparity_step_px);
    if (z_n >= o.min_range_m && z_n <= o.max_range_m) w.depth_of_steps[n] = static_cast<float>(z_n);
  }
  // Disparities at or above this round to a count beyond the table; clamped to 0 (NaN) before
  // the conversion to an integer, which then never overflows.
  const double steps_limit = static_cast<double>(max_steps) + 1.0;

  // x_u is padded like the rows (x_u[-1] and x_u[width] are read, and discarded, at the borders).
  w.x_u.assign(static_cast<size_t>(width) + 2, 0.0);
  w.y_v.resize(static_cast<size_t>(height));
  const double* x_u = w.x_u.data() + 1;
  for (int u = 0; u < width; ++u) w.x_u[u + 1] = (u - intrinsics.cx) / intrinsics.fx;
  for (int v = 0; v < height; ++v) w.y_v[v] = (v - intrinsics.cy) / intrinsics.fy;

  // The window of rows, see Workspace::rows: slot s holds input row v - 1 + s.
  const size_t padded = static_cast<size_t>(width) + 2;
  w.rows.assign(3 * padded, kNoReturn);
  const auto load = [&](int slot, int row) {
    float* target = w.rows.data() + slot * padded + 1;
    if (row >= height) {
      std::fill(target, target + width, kNoReturn);
    } else {
      // Infinities become NaN: the rules read both as "no return", and the edge test below
      // then needs to skip only NaN.
      const float* source = depth_m.data() + static_cast<size_t>(row) * width;
      std::transform(source, source + width, target,
                     [](float z) { return std::abs(z) <= kMaxFloat ? z : kNoReturn; });
    }
  };
  load(1, 0);
  load(2, 1);
  w.stream_seed.resize(static_cast<size_t>(width));
  w.normal.resize(static_cast<size_t>(width));
  std::uint64_t* stream_seed = w.stream_seed.data();
  double* normal = w.normal.data();
  const float* depth_of_steps = w.depth_of_steps.data();

  // The noise-free depths that may report a depth. The reported depths come from the step
  // counts n_first..n_last of the table; a noisy depth above fb / (n_first - 1/2) step rounds
  // to fewer steps, one below fb / (n_last + 1/2) step to more (1e-6 relative margins cover the
  // rounding of those expressions). The noise is below kMaxAbsNormal sigma(z).
  std::int64_t n_first = 1;
  while (n_first <= max_steps && !(w.depth_of_steps[n_first] == w.depth_of_steps[n_first])) {
    ++n_first;
  }
  std::int64_t n_last = max_steps;
  while (n_last >= n_first && !(w.depth_of_steps[n_last] == w.depth_of_steps[n_last])) --n_last;
  const double far_depth =
      steps_per_inverse_depth / (static_cast<double>(n_first) - 0.5) * (1.0 + 1e-6);
  const double near_depth =
      steps_per_inverse_depth / (static_cast<double>(n_last) + 0.5) * (1.0 - 1e-6);
  const bool any_in_range = n_first <= n_last;
  const NoiseAndQuantization noise{o.sigma_a_m,   o.sigma_b_per_m,         o.sigma_z0_m,
                                   step_per_z2,   steps_per_inverse_depth, steps_limit,
                                   depth_of_steps};
  const auto may_report = [&](double z) {
    if (!(z > 0.0 && z <= std::numeric_limits<double>::max()) || !any_in_range) return false;
    const double reach = kMaxAbsNormal * AxialSigma(z);
    return z - reach <= far_depth && z + reach >= near_depth;
  };

  for (int v = 0; v < height; ++v) {
    if (v > 0) {
      std::copy(w.rows.begin() + padded, w.rows.end(), w.rows.begin());
      load(2, v + 1);
    }
    const float* up = w.rows.data() + 1;
    const float* mid = up + padded;
    const float* down = mid + padded;
    const double y = w.y_v[v];
    const double y_a = v > 0 ? w.y_v[v - 1] : 0.0;  // Only used with a return above.
    const double y_b = v + 1 < height ? w.y_v[v + 1] : 0.0;

    // Runs of pixels that may report a depth: a pixel without a return, or one so far outside
    // the working range that no draw can bring it back, reports NaN without drawing (about half
    // of a room scene lies beyond 3.5 m). The test follows the scene's regions, so its branch is
    // well predicted.
    float* out = depth_m.data() + static_cast<size_t>(v) * width;
    int begin = 0;
    while (begin < width) {
      if (!may_report(mid[begin])) {
        out[begin++] = kNoReturn;
        continue;
      }
      int end = begin + 1;
      while (end < width && may_report(mid[end])) ++end;

      // The pixels' own streams, DeriveSeed(frame_seed, pixel index): each pixel's first draw
      // is its edge-drop uniform and its second its Gaussian, so one pixel's draws depend on
      // no other pixel. The Gaussians are drawn for every pixel of the run; the uniform only
      // near a discontinuity, below.
      common::ZigguratNormalsAsSecondDraws(frame_seed, static_cast<size_t>(v) * width + begin,
                                           end - begin, stream_seed + begin, normal + begin);

      // First the noise and the quantization of each pixel, then the rules on the noise-free
      // geometry for the pixels that are still in range: the rules only ever drop a pixel
      // and each pixel has its own draws, so the order changes no result, and a pixel that the
      // noise takes out of range skips the geometry.
      ReportNoisyDepths(noise, mid, normal, begin, end, out);

      for (int u = begin; u < end; ++u) {
        if (!(out[u] == out[u])) continue;  // Out of range already.
        const double z = mid[u];

        // Near a discontinuity: an 8-neighbour with a return further than the threshold away.
        // The largest |z_n - z| over the neighbours is the larger of max z_n - z and
        // z - min z_n (rounding is monotonic, so bit for bit): a minimum and a maximum over
        // the neighbours' floats instead of eight conversions and differences. The window holds
        // no infinities, so NaN is the only depth without a return, and the comparisons skip it
        // (without a neighbour, the extremes stay infinite and no difference is positive).
        float lowest = std::numeric_limits<float>::infinity(), highest = -lowest;
        for (const float z_n : {up[u - 1], up[u], up[u + 1], mid[u - 1], mid[u + 1], down[u - 1],
                                down[u], down[u + 1]}) {
          lowest = z_n < lowest ? z_n : lowest;
          highest = z_n > highest ? z_n : highest;
        }
        const double max_step = std::max(highest - z, z - lowest);
        if (max_step > threshold &&
            common::SplitMix64(stream_seed[u]).Uniform01() < o.edge_drop_probability) {
          out[u] = kNoReturn;
          continue;
        }

        // A neighbour on the same surface: with a return and within the edge threshold (NaN,
        // "no return" and "outside", fails the comparison).
        const double z_l = mid[u - 1], z_r = mid[u + 1], z_a = up[u], z_b = down[u];
        const bool left = std::abs(z_l - z) <= threshold, right = std::abs(z_r - z) <= threshold;
        const bool above = std::abs(z_a - z) <= threshold, below = std::abs(z_b - z) <= threshold;
        if (!((left || right) && (above || below))) continue;  // No normal, no test.

        // Grazing incidence, from the normal of the surface through the pixel's neighbours:
        // tangents by central differences where both neighbours are on the surface, one-sided
        // where one is (the pixel itself standing in for the missing one); the test
        // |n.r| < cos(max) |n| |r| squared, with r the pixel's ray direction (the depth z
        // scales r and cancels).
        const double x = x_u[u];
        const double zr = right ? z_r : z, xr = right ? x_u[u + 1] : x;
        const double zl = left ? z_l : z, xl = left ? x_u[u - 1] : x;
        const double zb = below ? z_b : z, yb = below ? y_b : y;
        const double za = above ? z_a : z, ya = above ? y_a : y;
        const double t_x = zr * xr - zl * xl, t_y = zr * y - zl * y, t_z = zr - zl;  // Row.
        const double s_x = zb * x - za * x, s_y = zb * yb - za * ya, s_z = zb - za;  // Column.
        const double n_x = t_y * s_z - t_z * s_y;
        const double n_y = t_z * s_x - t_x * s_z;
        const double n_z = t_x * s_y - t_y * s_x;
        const double n_dot_r = n_x * x + n_y * y + n_z;
        const double n_squared = n_x * n_x + n_y * n_y + n_z * n_z;
        const double r_squared = x * x + y * y + 1.0;
        if (n_dot_r * n_dot_r < cos2_max_incidence * n_squared * r_squared) out[u] = kNoReturn;
      }
      begin = end;
    }
  }
  return depth_m;
}

}  // namespace ipsim::sensors
