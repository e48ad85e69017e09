// Sensor models: structured-light depth noise, the wrist force-torque sensor and the joint
// encoders.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

#include "common/camera.h"
#include "common/random.h"
#include "common/rgbd_frame.h"
#include "sensors/depth_noise.h"
#include "sensors/force_torque_sensor.h"
#include "sensors/joint_encoders.h"

namespace ipsim::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

common::CameraIntrinsics Intrinsics(int width, int height) {
  common::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 525.0;
  k.fy = 525.0;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

std::vector<float> Flat(const common::CameraIntrinsics& k, double z) {
  return std::vector<float>(static_cast<size_t>(k.width) * k.height, static_cast<float>(z));
}

// The depth image of a plane through (0, 0, z0) whose normal is tilted by `angle` from the
// optical axis about the camera's y axis: n = (sin a, 0, cos a), z(u) = z0 / (1 + tan a x(u)).
std::vector<float> TiltedPlane(const common::CameraIntrinsics& k, double z0, double angle) {
  std::vector<float> depth(static_cast<size_t>(k.width) * k.height);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double x = (u - k.cx) / k.fx;
      depth[static_cast<size_t>(v) * k.width + u] =
          static_cast<float>(z0 / (1.0 + std::tan(angle) * x));
    }
  }
  return depth;
}

struct Stats {
  int returns = 0;
  double mean = 0.0;
  double std = 0.0;
};

Stats Statistics(const std::vector<float>& depth) {
  Stats s;
  double sum = 0.0, sum2 = 0.0;
  for (float z : depth) {
    if (!std::isfinite(z)) continue;
    ++s.returns;
    sum += z;
  }
  if (s.returns == 0) return s;
  s.mean = sum / s.returns;
  for (float z : depth) {
    if (std::isfinite(z)) sum2 += (z - s.mean) * (z - s.mean);
  }
  s.std = std::sqrt(sum2 / s.returns);
  return s;
}

int CountReturns(const std::vector<float>& depth) { return Statistics(depth).returns; }

// Bitwise equality, NaN included.
bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(DepthNoiseTest, DisabledReturnsTheInputUnchanged) {
  const common::CameraIntrinsics k = Intrinsics(32, 24);
  std::vector<float> depth = TiltedPlane(k, 1.0, 0.3);
  depth[5] = kNaN;
  depth[40] = 0.2f;  // Out of range: kept as is when disabled.
  depth[41] = 6.0f;
  DepthNoiseOptions options;
  options.enabled = false;
  const StructuredLightDepthNoise noise(options);
  EXPECT_TRUE(SameBits(noise.Apply(depth, k, 0), depth));
  EXPECT_TRUE(SameBits(noise.Apply(depth, k, 17), depth));
}

TEST(DepthNoiseTest, RejectsAnImageOfTheWrongSize) {
  const StructuredLightDepthNoise noise;
  EXPECT_THROW(noise.Apply(std::vector<float>(10, 1.0f), Intrinsics(4, 4), 0),
               std::invalid_argument);
  DepthNoiseOptions bad;
  bad.edge_drop_probability = 1.5;
  EXPECT_THROW(StructuredLightDepthNoise{bad}, std::invalid_argument);
}

TEST(DepthNoiseTest, AxialSigmaFollowsTheQuadraticModel) {
  const StructuredLightDepthNoise noise;
  EXPECT_NEAR(noise.AxialSigma(0.4), 0.0012, 1e-12);
  EXPECT_NEAR(noise.AxialSigma(1.0), 0.0012 + 0.0019 * 0.36, 1e-12);
  EXPECT_NEAR(noise.AxialSigma(3.0), 0.0012 + 0.0019 * 6.76, 1e-12);
}

TEST(DepthNoiseTest, EmpiricalStdOfAFlatPlaneMatchesSigmaAndGrowsWithDepthSquared) {
  const common::CameraIntrinsics k = Intrinsics(640, 480);
  const StructuredLightDepthNoise noise;
  double measured[2];
  const double depths[2] = {1.0, 2.0};
  for (int i = 0; i < 2; ++i) {
    const Stats s = Statistics(noise.Apply(Flat(k, depths[i]), k, 3));
    const double sigma = noise.AxialSigma(depths[i]);
    // A frontal plane loses almost no returns.
    EXPECT_GT(s.returns, 0.99 * k.width * k.height) << depths[i];
    EXPECT_NEAR(s.std, sigma, 0.2 * sigma) << "z = " << depths[i];
    // Unbiased up to the rounding to a disparity level.
    EXPECT_NEAR(s.mean, depths[i], noise.QuantizationStep(depths[i], k.fx)) << depths[i];
    measured[i] = s.std;
  }
  // sigma(2) / sigma(1) = 3.2: the growth is quadratic, not linear (which would give 2).
  const double model_ratio = noise.AxialSigma(2.0) / noise.AxialSigma(1.0);
  EXPECT_NEAR(measured[1] / measured[0], model_ratio, 0.2 * model_ratio);
  EXPECT_GT(measured[1] / measured[0], 2.5);
}

TEST(DepthNoiseTest, DepthIsQuantizedInDisparitySteps) {
  // A single row (no vertical neighbours, so no incidence test) sweeping 1.45 m to 1.55 m in
  // tiny steps, without Gaussian noise: the output takes only the disparity levels.
  const int n = 2000;
  common::CameraIntrinsics k = Intrinsics(n, 1);
  std::vector<float> depth(n);
  for (int u = 0; u < n; ++u) depth[u] = static_cast<float>(1.45 + 0.1 * u / (n - 1));
  DepthNoiseOptions options;
  options.sigma_a_m = 0.0;
  options.sigma_b_per_m = 0.0;
  const StructuredLightDepthNoise noise(options);
  const std::vector<float> out = noise.Apply(depth, k, 0);

  const double fb = k.fx * options.baseline_m;
  std::set<float> levels;
  for (int u = 0; u < n; ++u) {
    ASSERT_TRUE(std::isfinite(out[u]));
    // Within half a step of the input, and exactly on a level fx B / (m step).
    EXPECT_LE(std::abs(out[u] - depth[u]), 0.51 * noise.QuantizationStep(depth[u], k.fx));
    const double m = fb / out[u] / options.disparity_step_px;
    EXPECT_NEAR(m, std::round(m), 1e-3);
    levels.insert(out[u]);
  }
  ASSERT_GE(levels.size(), 10u);
  // Consecutive levels are z^2 / (fx B) * step apart (7.1 mm at 1.5 m with fx = 525).
  std::vector<float> sorted(levels.begin(), levels.end());
  for (size_t i = 1; i < sorted.size(); ++i) {
    const double z = 0.5 * (sorted[i] + sorted[i - 1]);
    const double expected = z * z / fb * options.disparity_step_px;
    EXPECT_NEAR(sorted[i] - sorted[i - 1], expected, 0.01 * expected);
  }
}

TEST(DepthNoiseTest, GrazingSurfacesLoseTheirReturnsFrontalOnesDoNot) {
  // A narrow field of view (64 px at fx = 525, +-3.5 degrees), so the incidence angle is about
  // the plane's tilt everywhere.
  const common::CameraIntrinsics k = Intrinsics(64, 48);
  const StructuredLightDepthNoise noise;
  const int pixels = k.width * k.height;
  const int frontal = CountReturns(noise.Apply(Flat(k, 1.5), k, 0));
  const int tilted_60 = CountReturns(noise.Apply(TiltedPlane(k, 1.5, 60.0 * kPi / 180), k, 0));
  const int grazing_80 = CountReturns(noise.Apply(TiltedPlane(k, 1.5, 80.0 * kPi / 180), k, 0));
  EXPECT_GE(frontal, 0.99 * pixels);
  EXPECT_GE(tilted_60, 0.95 * pixels);
  EXPECT_LE(grazing_80, 0.1 * pixels);
}

TEST(DepthNoiseTest, PixelsAlongDepthDiscontinuitiesAreDropped) {
  // Left half at 1.0 m, right half at 1.5 m: columns 31 and 32 touch the discontinuity.
  const common::CameraIntrinsics k = Intrinsics(64, 480);
  std::vector<float> depth(static_cast<size_t>(k.width) * k.height);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) depth[v * k.width + u] = u < 32 ? 1.0f : 1.5f;
  }
  DepthNoiseOptions options;
  const StructuredLightDepthNoise noise(options);
  const std::vector<float> out = noise.Apply(depth, k, 4);
  int edge_dropped = 0, other_dropped = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const bool dropped = !std::isfinite(out[v * k.width + u]);
      if (u == 31 || u == 32) {
        edge_dropped += dropped;
      } else {
        other_dropped += dropped;
      }
    }
  }
  // 960 edge pixels, each dropped with probability 0.5 (standard deviation of the fraction 0.016).
  EXPECT_NEAR(edge_dropped / 960.0, options.edge_drop_probability, 0.08);
  EXPECT_EQ(other_dropped, 0);

  options.edge_drop_probability = 1.0;
  const std::vector<float> all = StructuredLightDepthNoise(options).Apply(depth, k, 4);
  for (int v = 0; v < k.height; ++v) {
    EXPECT_FALSE(std::isfinite(all[v * k.width + 31]));
    EXPECT_FALSE(std::isfinite(all[v * k.width + 32]));
    EXPECT_TRUE(std::isfinite(all[v * k.width + 30]));
    EXPECT_TRUE(std::isfinite(all[v * k.width + 33]));
  }
}

TEST(DepthNoiseTest, NanInputStaysNanAndLeavesItsNeighboursAlone) {
  const common::CameraIntrinsics k = Intrinsics(64, 48);
  const std::vector<float> clean = Flat(k, 1.2);
  std::vector<float> holes = clean;
  const std::vector<int> nan_pixels = {
      0, 10 * 64 + 10, 10 * 64 + 11, 11 * 64 + 10, 30 * 64 + 40, 48 * 64 - 1};
  for (int i : nan_pixels) holes[i] = kNaN;
  DepthNoiseOptions options;
  options.edge_drop_probability = 1.0;  // A hole taken for a discontinuity would drop its ring.
  const StructuredLightDepthNoise noise(options);
  const std::vector<float> a = noise.Apply(clean, k, 9);
  const std::vector<float> b = noise.Apply(holes, k, 9);
  std::set<int> nans(nan_pixels.begin(), nan_pixels.end());
  for (size_t i = 0; i < a.size(); ++i) {
    if (nans.count(static_cast<int>(i))) {
      EXPECT_TRUE(std::isnan(b[i])) << i;
    } else {
      ASSERT_TRUE(std::isfinite(b[i])) << i;
      EXPECT_EQ(a[i], b[i]) << i;
    }
  }
}

TEST(DepthNoiseTest, ReturnsOutsideTheWorkingRangeAreDropped) {
  const common::CameraIntrinsics k = Intrinsics(32, 24);
  const StructuredLightDepthNoise noise;
  EXPECT_EQ(CountReturns(noise.Apply(Flat(k, 0.4), k, 0)), 0);
  EXPECT_EQ(CountReturns(noise.Apply(Flat(k, 4.0), k, 0)), 0);
  EXPECT_GE(CountReturns(noise.Apply(Flat(k, 3.0), k, 0)), 0.99 * 32 * 24);
}

TEST(DepthNoiseTest, IsDeterministicPerSeedAndFrame) {
  const common::CameraIntrinsics k = Intrinsics(64, 48);
  const std::vector<float> depth = TiltedPlane(k, 1.5, 0.5);
  DepthNoiseOptions options;
  options.seed = 11;
  const StructuredLightDepthNoise noise(options);
  const std::vector<float> frame3 = noise.Apply(depth, k, 3);
  EXPECT_TRUE(SameBits(frame3, StructuredLightDepthNoise(options).Apply(depth, k, 3)));
  auto differing = [](const std::vector<float>& a, const std::vector<float>& b) {
    int n = 0;
    for (size_t i = 0; i < a.size(); ++i) n += (a[i] != b[i]);
    return n;
  };
  const int pixels = k.width * k.height;
  // Most pixels land on another disparity level for another frame or seed.
  EXPECT_GT(differing(frame3, noise.Apply(depth, k, 4)), pixels / 3);
  options.seed = 12;
  EXPECT_GT(differing(frame3, StructuredLightDepthNoise(options).Apply(depth, k, 3)), pixels / 3);
}

TEST(DepthNoiseTest, APixelDependsOnlyOnItsNeighbourhood) {
  // Changing depths (a return lost, a step, a far pixel moved) leaves every pixel outside their
  // 3 x 3 neighbourhoods unchanged, bit for bit: each pixel has its own stream, and its rules
  // read only its 8-neighbours.
  const common::CameraIntrinsics k = Intrinsics(64, 48);
  const std::vector<float> depth = TiltedPlane(k, 1.5, 0.5);
  std::vector<float> changed = depth;
  const std::vector<std::array<int, 2>> changes = {{{3, 5}}, {{40, 20}}, {{63, 47}}, {{10, 0}}};
  changed[5 * 64 + 3] = kNaN;
  changed[20 * 64 + 40] += 0.3f;
  changed[47 * 64 + 63] = 3.4f;
  changed[0 * 64 + 10] = 0.7f;
  const StructuredLightDepthNoise noise;
  const std::vector<float> a = noise.Apply(depth, k, 2);
  const std::vector<float> b = noise.Apply(changed, k, 2);
  int compared = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      bool near_change = false;
      for (const auto& [cu, cv] : changes) {
        near_change |= std::abs(u - cu) <= 1 && std::abs(v - cv) <= 1;
      }
      if (near_change) continue;
      ++compared;
      const size_t i = static_cast<size_t>(v) * k.width + u;
      EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(float)), 0) << u << ", " << v;
    }
  }
  EXPECT_GT(compared, 3000);
}

TEST(DepthNoiseTest, EachPixelDrawsFromItsOwnDocumentedStream) {
  // A frontal plane without edges or grazing pixels: every pixel reports
  // QuantizeDepth(z + sqrt(sigma^2 - step^2 / 12) n), n the second draw (ZigguratNormal) of the
  // stream DeriveSeed(DeriveSeed(seed, frame), pixel index), whose first draw is the edge one.
  const common::CameraIntrinsics k = Intrinsics(37, 29);  // Odd: also the pixels after pairs.
  const double z = 1.7;
  DepthNoiseOptions options;
  options.seed = 123;
  const StructuredLightDepthNoise noise(options);
  const std::uint64_t frame = 8;
  const std::vector<float> out = noise.Apply(Flat(k, z), k, frame);
  const double sigma = noise.AxialSigma(z);
  const double step = noise.QuantizationStep(z, k.fx);
  const double deviation = std::sqrt(sigma * sigma - step * step / 12.0);
  int returns = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    common::SplitMix64 rng(common::DeriveSeed(common::DeriveSeed(options.seed, frame), i));
    rng.Uniform01();
    const double z_noisy = z + deviation * common::ZigguratNormal(rng);
    const double expected = noise.QuantizeDepth(z_noisy, k.fx);
    ASSERT_TRUE(std::isfinite(out[i])) << i;
    EXPECT_NEAR(out[i], expected, 1e-6 * z) << i;
    returns += std::isfinite(out[i]);
  }
  EXPECT_EQ(returns, k.width * k.height);
}

TEST(DepthNoiseTest, DepthsJustOutsideTheRangeReturnWhenTheNoiseBringsThemIn) {
  // Pixels beyond the range by more than the noise can reach are dropped without drawing; just
  // beyond it (one sigma past either end) a part still comes back inside, as the model says
  // (at 3.5 m the quantization step, 39 mm, is twice sigma, so the part is large there).
  const common::CameraIntrinsics k = Intrinsics(64, 48);
  const StructuredLightDepthNoise noise;
  const double z = 3.5 + noise.AxialSigma(3.5);
  const int returns = CountReturns(noise.Apply(Flat(k, z), k, 1));
  EXPECT_GT(returns, 0.05 * k.width * k.height);
  EXPECT_LT(returns, 0.95 * k.width * k.height);
  const double near = 0.5 - noise.AxialSigma(0.5);
  const int near_returns = CountReturns(noise.Apply(Flat(k, near), k, 1));
  EXPECT_GT(near_returns, 0.05 * k.width * k.height);
  EXPECT_LT(near_returns, 0.4 * k.width * k.height);
}

TEST(DepthNoiseTest, InfiniteDepthsAreNoReturnsLikeNan) {
  const common::CameraIntrinsics k = Intrinsics(16, 12);
  std::vector<float> with_nan = Flat(k, 1.2), with_inf = Flat(k, 1.2);
  for (int i : {0, 17, 18, 100, 191}) {
    with_nan[i] = kNaN;
    with_inf[i] = (i % 2 ? -1.0f : 1.0f) * std::numeric_limits<float>::infinity();
  }
  const StructuredLightDepthNoise noise;
  EXPECT_TRUE(SameBits(noise.Apply(with_nan, k, 5), noise.Apply(with_inf, k, 5)));
}

TEST(ZigguratNormalsAsSecondDrawsTest, MatchesTheScalarCallsBitForBit) {
  const std::uint64_t seed = 77;
  const size_t n = 20000;  // About 200 draws leave the ziggurat's fast path.
  std::vector<std::uint64_t> seeds(n);
  std::vector<double> normals(n);
  common::ZigguratNormalsAsSecondDraws(seed, 1000, n, seeds.data(), normals.data());
  for (size_t k = 0; k < n; ++k) {
    ASSERT_EQ(seeds[k], common::DeriveSeed(seed, 1000 + k)) << k;
    common::SplitMix64 rng(seeds[k]);
    rng.Next();
    ASSERT_EQ(normals[k], common::ZigguratNormal(rng)) << k;
  }
}

// --- Force-torque sensor ---------------------------------------------------------------------

ForceTorqueSensorOptions Noiseless() {
  ForceTorqueSensorOptions o;
  o.force_noise_std_N = 0.0;
  o.torque_noise_std_Nm = 0.0;
  o.bias_force_std_N = 0.0;
  o.bias_torque_std_Nm = 0.0;
  return o;
}

TEST(ForceTorqueSensorTest, BiasAndNoiseHaveTheConfiguredStatistics) {
  ForceTorqueSensorOptions options;
  options.seed = 5;
  ForceTorqueSensor sensor(options);
  const Eigen::Vector3d force(1.0, -2.0, 3.0), torque(0.1, -0.2, 0.3);
  const int n = 20000;
  Eigen::Vector3d sum_f = Eigen::Vector3d::Zero(), sum2_f = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_t = Eigen::Vector3d::Zero(), sum2_t = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const ForceTorqueReading r = sensor.Read(force, torque, k / options.sample_rate_hz);
    ASSERT_TRUE(r.valid);
    ASSERT_EQ(r.sample, k);
    sum_f += r.force_N;
    sum2_f += r.force_N.cwiseProduct(r.force_N);
    sum_t += r.torque_Nm;
    sum2_t += r.torque_Nm.cwiseProduct(r.torque_Nm);
  }
  const Eigen::Vector3d mean_f = sum_f / n, mean_t = sum_t / n;
  const Eigen::Vector3d std_f = (sum2_f / n - mean_f.cwiseProduct(mean_f)).cwiseSqrt();
  const Eigen::Vector3d std_t = (sum2_t / n - mean_t.cwiseProduct(mean_t)).cwiseSqrt();
  // Noise plus the uniform rounding error of a count.
  const double sf =
      std::hypot(options.force_noise_std_N, options.force_resolution_N / std::sqrt(12));
  const double st =
      std::hypot(options.torque_noise_std_Nm, options.torque_resolution_Nm / std::sqrt(12));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean_f[i], force[i] + sensor.bias_force_N()[i], 4 * sf / std::sqrt(n));
    EXPECT_NEAR(mean_t[i], torque[i] + sensor.bias_torque_Nm()[i], 4 * st / std::sqrt(n));
    EXPECT_NEAR(std_f[i], sf, 0.05 * sf);
    EXPECT_NEAR(std_t[i], st, 0.05 * st);
  }
  // The bias is a real offset (drawn with 1 N and 0.05 N m standard deviation), fixed by the
  // seed and different for another seed.
  EXPECT_GT(sensor.bias_force_N().norm(), 0.0);
  EXPECT_LT(sensor.bias_force_N().cwiseAbs().maxCoeff(), 5 * options.bias_force_std_N);
  EXPECT_EQ(ForceTorqueSensor(options).bias_force_N(), sensor.bias_force_N());
  options.seed = 6;
  EXPECT_NE(ForceTorqueSensor(options).bias_force_N(), sensor.bias_force_N());
  // A configured bias without a random part is taken as is.
  ForceTorqueSensorOptions fixed = Noiseless();
  fixed.bias_force_N = Eigen::Vector3d(0.5, 0.0, -1.0);
  EXPECT_EQ(ForceTorqueSensor(fixed).bias_force_N(), fixed.bias_force_N);
}

TEST(ForceTorqueSensorTest, ReadingsAreQuantizedToTheResolution) {
  ForceTorqueSensorOptions options = Noiseless();
  ForceTorqueSensor sensor(options);
  common::SplitMix64 rng(3);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d f(100 * rng.Uniform01() - 50, 100 * rng.Uniform01() - 50,
                            300 * rng.Uniform01() - 150);
    const Eigen::Vector3d t(rng.Uniform01() - 0.5, rng.Uniform01() - 0.5, rng.Uniform01() - 0.5);
    const ForceTorqueReading r = sensor.Read(f, t, k / options.sample_rate_hz);
    for (int i = 0; i < 3; ++i) {
      const double counts_f = r.force_N[i] / options.force_resolution_N;
      const double counts_t = r.torque_Nm[i] / options.torque_resolution_Nm;
      EXPECT_NEAR(counts_f, std::round(counts_f), 1e-9);
      EXPECT_NEAR(counts_t, std::round(counts_t), 1e-9);
      EXPECT_LE(std::abs(r.force_N[i] - f[i]), 0.5 * options.force_resolution_N + 1e-12);
      EXPECT_LE(std::abs(r.torque_Nm[i] - t[i]), 0.5 * options.torque_resolution_Nm + 1e-12);
    }
  }
}

TEST(ForceTorqueSensorTest, SaturatesAtTheRangesAndFlagsTheChannel) {
  ForceTorqueSensor sensor;  // Default noise and bias: far from the ranges used below.
  const ForceTorqueReading r =
      sensor.Read(Eigen::Vector3d(-200.0, 10.0, 450.0), Eigen::Vector3d(0.5, -0.5, 12.0), 0.0);
  ASSERT_TRUE(r.valid);
  EXPECT_EQ(r.force_N[0], -130.0);
  EXPECT_EQ(r.force_N[2], 400.0);
  EXPECT_EQ(r.torque_Nm[2], 10.0);
  const std::array<bool, 6> expected = {true, false, true, false, false, true};
  EXPECT_EQ(r.saturated, expected);
  EXPECT_TRUE(r.AnySaturated());
  // Fx at 129 N is inside the range (the bias is about 1 N).
  ForceTorqueSensor clean(Noiseless());
  const ForceTorqueReading inside =
      clean.Read(Eigen::Vector3d(129.0, -129.0, 399.0), Eigen::Vector3d(9.9, -9.9, 9.9), 0.0);
  EXPECT_FALSE(inside.AnySaturated());
  EXPECT_NEAR(inside.force_N[0], 129.0, 1e-12);
}

TEST(ForceTorqueSensorTest, TareRemovesBiasAndStaticLoad) {
  ForceTorqueSensorOptions options;
  options.seed = 21;
  options.bias_force_std_N = 3.0;
  options.bias_torque_std_Nm = 0.2;
  ForceTorqueSensor sensor(options);
  // The hand's weight hangs on the sensor while it tares.
  const Eigen::Vector3d hand_force(0.0, 0.0, -12.0), hand_torque(0.3, 0.0, 0.0);
  const int n = 100;
  std::vector<ForceTorqueReading> at_rest;
  for (int k = 0; k < n; ++k) {
    at_rest.push_back(sensor.Read(hand_force, hand_torque, k / options.sample_rate_hz));
  }
  EXPECT_GT((at_rest.back().force_N - hand_force).norm(), 0.5);  // The bias is visible.
  sensor.Tare(at_rest);

  // A contact force adds to the load after the tare: the reading shows only the contact.
  const Eigen::Vector3d contact(2.0, -1.0, 0.5);
  Eigen::Vector3d sum_f = Eigen::Vector3d::Zero(), sum_t = Eigen::Vector3d::Zero();
  for (int k = n; k < 2 * n; ++k) {
    const ForceTorqueReading r =
        sensor.Read(hand_force + contact, hand_torque, k / options.sample_rate_hz);
    sum_f += r.force_N;
    sum_t += r.torque_Nm;
  }
  // The tare's error and the later mean's error are each noise / sqrt(n).
  const double sf =
      std::hypot(options.force_noise_std_N, options.force_resolution_N / std::sqrt(12));
  const double st =
      std::hypot(options.torque_noise_std_Nm, options.torque_resolution_Nm / std::sqrt(12));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sum_f[i] / n, contact[i], 4 * sf * std::sqrt(2.0 / n));
    EXPECT_NEAR(sum_t[i] / n, 0.0, 4 * st * std::sqrt(2.0 / n));
  }
  sensor.ClearTare();
  const ForceTorqueReading untared = sensor.Read(hand_force, hand_torque, 1.0);
  EXPECT_NEAR(untared.force_N[2], hand_force[2] + sensor.bias_force_N()[2], 0.3);

  std::vector<ForceTorqueReading> unusable(3);  // Default readings are invalid.
  EXPECT_THROW(sensor.Tare(unusable), std::invalid_argument);
}

TEST(ForceTorqueSensorTest, SamplesAndHoldsAtTheRate) {
  ForceTorqueSensorOptions options = Noiseless();
  options.sample_rate_hz = 100.0;
  ForceTorqueSensor sensor(options);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const ForceTorqueReading first = sensor.Read(Eigen::Vector3d(1, 0, 0), zero, 0.0);
  // Later queries in the same 10 ms period return the sample made at t = 0.
  for (double t : {0.001, 0.005, 0.0099}) {
    const ForceTorqueReading r = sensor.Read(Eigen::Vector3d(5, 0, 0), zero, t);
    EXPECT_EQ(r.sample, 0);
    EXPECT_EQ(r.time, 0.0);
    EXPECT_EQ(r.force_N, first.force_N);
  }
  const ForceTorqueReading next = sensor.Read(Eigen::Vector3d(5, 0, 0), zero, 0.01);
  EXPECT_EQ(next.sample, 1);
  EXPECT_DOUBLE_EQ(next.time, 0.01);
  EXPECT_EQ(next.force_N[0], 5.0);
  // Times computed as k * period stay in sample k.
  for (int k = 0; k <= 1000; ++k) EXPECT_EQ(sensor.SampleIndex(k * 0.01), k);

  // A sample's noise depends on its index only, not on how often the sensor is queried.
  ForceTorqueSensorOptions noisy;
  noisy.sample_rate_hz = 100.0;
  ForceTorqueSensor often(noisy), rarely(noisy);
  const Eigen::Vector3d f(3, 2, 1), t(0.1, 0.1, 0.1);
  for (int ms = 0; ms < 200; ++ms) {
    const ForceTorqueReading a = often.Read(f, t, ms * 0.001);
    if (ms % 10 == 0) {
      const ForceTorqueReading b = rarely.Read(f, t, ms * 0.001);
      EXPECT_EQ(a.sample, b.sample);
      EXPECT_EQ(a.force_N, b.force_N);
      EXPECT_EQ(a.torque_Nm, b.torque_Nm);
    }
  }
}

TEST(ForceTorqueSensorTest, NanWrenchGivesAnInvalidReadingWithoutNan) {
  ForceTorqueSensor sensor;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ForceTorqueReading r =
      sensor.Read(Eigen::Vector3d(1.0, nan, 0.0), Eigen::Vector3d::Zero(), 0.0);
  EXPECT_FALSE(r.valid);
  EXPECT_TRUE(r.force_N.allFinite());
  EXPECT_TRUE(r.torque_Nm.allFinite());
  EXPECT_FALSE(r.AnySaturated());
  const ForceTorqueReading bad_torque =
      sensor.Read(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, nan), 0.002);
  EXPECT_FALSE(bad_torque.valid);
  EXPECT_FALSE(sensor.Read(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), nan).valid);
  // The next sample with a finite wrench is valid again.
  EXPECT_TRUE(sensor.Read(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.004).valid);
}

// --- Joint encoders --------------------------------------------------------------------------

TEST(JointEncodersTest, WamResolutionIsMotorCountsTimesGearRatio) {
  const std::vector<double> cpr = WamJointCountsPerRevolution();
  ASSERT_EQ(cpr.size(), 7u);
  EXPECT_DOUBLE_EQ(cpr[0], 4096.0 * 42.0);
  EXPECT_DOUBLE_EQ(cpr[3], 4096.0 * 18.0);
  EXPECT_DOUBLE_EQ(cpr[6], 4096.0 * 14.93);
}

TEST(JointEncodersTest, QuantizationErrorIsAtMostHalfACount) {
  const std::vector<double> cpr = {4096.0, 1000.0, 4096.0 * 42.0};
  common::SplitMix64 rng(8);
  double worst_in_counts = 0.0;
  for (int trial = 0; trial < 10000; ++trial) {
    Eigen::VectorXd q(3);
    for (int i = 0; i < 3; ++i) q[i] = 4 * kPi * (rng.Uniform01() - 0.5);
    const Eigen::VectorXd quantized = QuantizeJointPositions(q, cpr);
    for (int i = 0; i < 3; ++i) {
      const double error_counts = std::abs(quantized[i] - q[i]) * cpr[i] / (2 * kPi);
      EXPECT_LE(error_counts, 0.5 + 1e-9);
      worst_in_counts = std::max(worst_in_counts, error_counts);
      const double counts = quantized[i] * cpr[i] / (2 * kPi);
      EXPECT_NEAR(counts, std::round(counts), 1e-6);
    }
  }
  // The bound is tight: some draws come close to half a count.
  EXPECT_GT(worst_in_counts, 0.49);
  EXPECT_THROW(QuantizeJointPositions(Eigen::VectorXd::Zero(2), cpr), std::invalid_argument);
}

TEST(JointEncodersTest, VelocityOfAConstantSpeedRamp) {
  JointEncoderOptions options;
  options.counts_per_revolution = {4096.0, 4096.0 * 42.0};
  options.sample_rate_hz = 500.0;
  JointEncoders encoders(options);
  // Joint 0 moves 0.3 counts per period (less than a count), joint 1 about 100 counts.
  const Eigen::Vector2d speed(0.3 * 2 * kPi / 4096.0 * 500.0, 0.5);
  const Eigen::Vector2d q0(0.1, -1.0);
  const int samples = 1000;
  Eigen::Vector2d sum_velocity = Eigen::Vector2d::Zero();
  JointEncoderReading first, last;
  for (int k = 0; k < samples; ++k) {
    const double t = k / options.sample_rate_hz;
    const JointEncoderReading r = encoders.Read(q0 + speed * t, t);
    ASSERT_EQ(r.sample, k);
    if (k == 0) {
      EXPECT_FALSE(r.velocity_valid);
      EXPECT_EQ(r.velocity, Eigen::Vector2d::Zero());
      first = r;
      continue;
    }
    ASSERT_TRUE(r.velocity_valid);
    for (int i = 0; i < 2; ++i) {
      // Each position is within half a count, so one difference is within a count per period.
      const double count_rate = 2 * kPi / options.counts_per_revolution[i] * 500.0;
      EXPECT_LE(std::abs(r.velocity[i] - speed[i]), count_rate + 1e-9);
      // The velocity is a whole number of counts per period.
      EXPECT_NEAR(r.velocity[i] / count_rate, std::round(r.velocity[i] / count_rate), 1e-6);
    }
    sum_velocity += r.velocity;
    last = r;
  }
  // The differences telescope: the mean velocity is the speed to within a count over the ramp.
  const double duration = (samples - 1) / options.sample_rate_hz;
  for (int i = 0; i < 2; ++i) {
    const double count = 2 * kPi / options.counts_per_revolution[i];
    EXPECT_NEAR(sum_velocity[i] / (samples - 1), speed[i], count / duration + 1e-9);
    EXPECT_NEAR((last.position[i] - first.position[i]) / duration, speed[i],
                count / duration + 1e-9);
  }
}

TEST(JointEncodersTest, HoldsWithinAPeriodAndDifferencesOverSkippedSamples) {
  JointEncoderOptions options;
  options.counts_per_revolution = {4096.0 * 10};
  options.sample_rate_hz = 100.0;
  JointEncoders encoders(options);
  Eigen::VectorXd q(1);
  q[0] = 0.0;
  encoders.Read(q, 0.0);
  q[0] = 1.0;
  const JointEncoderReading held = encoders.Read(q, 0.005);
  EXPECT_EQ(held.sample, 0);
  EXPECT_EQ(held.position[0], 0.0);
  // Samples 1 to 4 were never queried: the difference spans 5 periods.
  const JointEncoderReading r = encoders.Read(q, 0.05);
  EXPECT_EQ(r.sample, 5);
  ASSERT_TRUE(r.velocity_valid);
  EXPECT_NEAR(r.velocity[0], r.position[0] / 0.05, 1e-9);
  EXPECT_NEAR(r.velocity[0], 20.0, 2 * kPi / 40960.0 / 0.05);
  Eigen::VectorXd bad(1);
  bad[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(encoders.Read(bad, 0.06), std::invalid_argument);
}

}  // namespace
}  // namespace ipsim::sensors
