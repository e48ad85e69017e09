// The project's RNG family: SplitMix64 reference outputs, normal moments and tails (polar and
// ziggurat), determinism and the independence of derived streams.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include "common/random.h"

namespace ipsim::common {
namespace {

TEST(SplitMix64Test, MatchesReferenceOutputsForSeedZero) {
  // The published SplitMix64 sequence for seed 0 (Vigna's splitmix64.c).
  SplitMix64 rng(0);
  const std::uint64_t expected[] = {0xE220A8397B1DCDAFULL, 0x6E789E6AA1B965F4ULL,
                                    0x06C45D188009454FULL, 0xF88BB8A8724C81ECULL,
                                    0x1B39896A51A8749BULL};
  for (std::uint64_t e : expected) EXPECT_EQ(rng.Next(), e);
}

TEST(SplitMix64Test, MatchesReferenceOutputsForSeed1234567) {
  // The sequence of the Rosetta Code SplitMix64 task for seed 1234567.
  SplitMix64 rng(1234567);
  const std::uint64_t expected[] = {6457827717110365317ULL, 3203168211198807973ULL,
                                    9817491932198370423ULL, 4593380528125082431ULL,
                                    16408922859458223821ULL};
  for (std::uint64_t e : expected) EXPECT_EQ(rng.Next(), e);
}

TEST(SplitMix64Test, Uniform01UsesTheTop53Bits) {
  SplitMix64 a(99);
  SplitMix64 b(99);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.Uniform01();
    EXPECT_EQ(u, static_cast<double>(b.Next() >> 11) / 9007199254740992.0);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(SplitMix64Test, Uniform01HasUniformMoments) {
  SplitMix64 rng(2024);
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform01();
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 0.5, 0.005);                         // Standard error 0.0009.
  EXPECT_NEAR(sum2 / n - mean * mean, 1.0 / 12, 0.002);  // Standard error 0.0003.
}

TEST(StandardNormalTest, HasZeroMeanUnitVarianceAndNormalKurtosis) {
  SplitMix64 rng(7);
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  int beyond_two_sigma = 0;
  for (int i = 0; i < n; ++i) {
    const double x = StandardNormal(rng);
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    if (std::abs(x) > 2.0) ++beyond_two_sigma;
  }
  // Tolerances are about 4.5 standard errors (1/sqrt(n), sqrt(2/n), sqrt(96/n)).
  EXPECT_NEAR(sum / n, 0.0, 0.015);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
  EXPECT_NEAR(sum4 / n, 3.0, 0.15);
  // P(|x| > 2) = 0.0455 for a normal; a uniform or triangular shape would be far off.
  EXPECT_NEAR(static_cast<double>(beyond_two_sigma) / n, 0.0455, 0.003);
}

TEST(StandardNormalTest, IsDeterministicForASeed) {
  SplitMix64 a(31337);
  SplitMix64 b(31337);
  SplitMix64 c(31338);
  int differing = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = StandardNormal(a);
    EXPECT_EQ(x, StandardNormal(b));
    if (x != StandardNormal(c)) ++differing;
  }
  EXPECT_EQ(differing, 1000);
}

// P(|x| > a) of a standard normal.
double TwoSidedTail(double a) { return std::erfc(a / std::sqrt(2.0)); }

TEST(ZigguratNormalTest, MatchesTheNormalDistributionInMomentsAndTails) {
  SplitMix64 rng(7);
  const int n = 1000000;
  double sum = 0.0, sum2 = 0.0, sum3 = 0.0, sum4 = 0.0;
  // Thresholds inside the rectangles, near the top layers, at the tail's start R = 3.44 and in
  // the tail: each path of the method (rectangle, wedge, tail) must give the normal's mass.
  const std::vector<double> thresholds = {0.5, 1.0, 2.0, 3.0, 3.442619855899, 4.0};
  std::vector<int> beyond(thresholds.size(), 0);
  for (int i = 0; i < n; ++i) {
    const double x = ZigguratNormal(rng);
    sum += x;
    sum2 += x * x;
    sum3 += x * x * x;
    sum4 += x * x * x * x;
    for (size_t t = 0; t < thresholds.size(); ++t) beyond[t] += std::abs(x) > thresholds[t];
  }
  // Tolerances are about 4.5 standard errors (1/sqrt(n), sqrt(2/n), sqrt(15/n), sqrt(96/n)).
  EXPECT_NEAR(sum / n, 0.0, 0.0045);
  EXPECT_NEAR(sum2 / n, 1.0, 0.0064);
  EXPECT_NEAR(sum3 / n, 0.0, 0.018);
  EXPECT_NEAR(sum4 / n, 3.0, 0.045);
  for (size_t t = 0; t < thresholds.size(); ++t) {
    const double p = TwoSidedTail(thresholds[t]);
    const double standard_error = std::sqrt(p * (1.0 - p) / n);
    EXPECT_NEAR(static_cast<double>(beyond[t]) / n, p, 4.5 * standard_error + 1e-6)
        << "P(|x| > " << thresholds[t] << ")";
  }
}

TEST(ZigguratNormalTest, IsSymmetricAndDeterministicForASeed) {
  SplitMix64 a(31337);
  SplitMix64 b(31337);
  SplitMix64 c(31338);
  int differing = 0;
  int positive = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = ZigguratNormal(a);
    EXPECT_EQ(x, ZigguratNormal(b));
    if (x != ZigguratNormal(c)) ++differing;
    positive += x > 0.0;
  }
  EXPECT_EQ(differing, n);
  EXPECT_NEAR(static_cast<double>(positive) / n, 0.5, 4.5 * 0.5 / std::sqrt(n));
}

TEST(DeriveSeedTest, DistinctIdsGiveDistinctSeeds) {
  for (std::uint64_t seed : {0ULL, 1ULL, 42ULL, 0xFFFFFFFFFFFFFFFFULL}) {
    std::set<std::uint64_t> seeds;
    for (std::uint64_t id = 0; id < 10000; ++id) seeds.insert(DeriveSeed(seed, id));
    EXPECT_EQ(seeds.size(), 10000u) << "seed " << seed;
  }
  // Distinct scenario seeds with the same stream id differ too, and (seed, id) is not symmetric.
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(2, 0));
  EXPECT_NE(DeriveSeed(1, 2), DeriveSeed(2, 1));
  EXPECT_EQ(DeriveSeed(5, 9), DeriveSeed(5, 9));
}

TEST(DeriveSeedTest, AdjacentStreamsAreUncorrelated) {
  // Streams of consecutive frame indices must not be shifted copies of each other (as plain
  // seed + id would make them for SplitMix64).
  const int n = 20000;
  for (std::uint64_t id = 0; id < 4; ++id) {
    SplitMix64 a(DeriveSeed(123, id));
    SplitMix64 b(DeriveSeed(123, id + 1));
    std::vector<double> xa(n), xb(n);
    for (int i = 0; i < n; ++i) {
      xa[i] = a.Uniform01() - 0.5;
      xb[i] = b.Uniform01() - 0.5;
    }
    // Correlation at lags -1, 0 and 1; each has standard error 1/sqrt(n) = 0.007.
    for (int lag = -1; lag <= 1; ++lag) {
      double sab = 0.0, saa = 0.0, sbb = 0.0;
      for (int i = 1; i + 1 < n; ++i) {
        sab += xa[i] * xb[i + lag];
        saa += xa[i] * xa[i];
        sbb += xb[i + lag] * xb[i + lag];
      }
      EXPECT_LT(std::abs(sab / std::sqrt(saa * sbb)), 0.035) << "id " << id << " lag " << lag;
    }
  }
}

}  // namespace
}  // namespace ipsim::common
