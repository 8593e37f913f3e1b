/// @file Statistical property tests of core/counter_rng.
///
/// Invariants checked:
///  - a draw is a pure function of (key, position): two generators started at
///    the same position agree, and position n + 1 is the draw after n;
///  - the first draws of consecutive positions (one per pixel, as the depth
///    noise model uses them) are uniform: chi-square of the top 8 bits, the
///    frequency of every bit, and independence of neighbouring positions;
///  - Normal() follows N(0, 1): Kolmogorov-Smirnov distance, mean and variance,
///    and the fraction beyond the ziggurat's base edge (the tail path);
///  - the ziggurat layers have equal areas and cover the curve.
/// Draws use the seed in $STOWSIM_TEST_SEED (default 20240601) and
/// $STOWSIM_TEST_COUNT draws (default 1000000) so a failure can be replayed;
/// every bound is at least 5 standard errors wide (or the 1e-6 critical value).

#include "core/counter_rng.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.h"

namespace stowsim {
namespace {

uint64_t TestSeed() {
  const char* env = std::getenv("STOWSIM_TEST_SEED");
  return env != nullptr ? std::strtoull(env, nullptr, 10) : 20240601ULL;
}

int TestCount() {
  const char* env = std::getenv("STOWSIM_TEST_COUNT");
  return env != nullptr ? std::atoi(env) : 1000000;
}

uint64_t Key() { return Rng::DeriveSeed(TestSeed(), 1); }

TEST(CounterRngTest, DrawIsAFunctionOfKeyAndPosition) {
  CounterRng a(Key(), 1000);
  CounterRng b(Key(), 999);
  b.Next();
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a.Next(), b.Next()) << "draw " << i;
  EXPECT_NE(CounterRng(Key(), 0).Next(), CounterRng(Key() + 1, 0).Next());
}

TEST(CounterRngTest, FirstDrawsOfConsecutivePositionsAreUniform) {
  const int n = TestCount();
  std::vector<int> bins(256, 0), bit_ones(64, 0);
  std::vector<int> pairs(16 * 16, 0);
  int previous_nibble = 0;
  for (int i = 0; i < n; ++i) {
    const uint64_t w = CounterRng(Key(), static_cast<uint64_t>(i) << 8).Next();
    ++bins[w >> 56];
    for (int b = 0; b < 64; ++b) bit_ones[b] += (w >> b) & 1;
    const int nibble = static_cast<int>(w >> 60);
    if (i > 0) ++pairs[16 * previous_nibble + nibble];
    previous_nibble = nibble;
  }
  const auto chi_square = [](const std::vector<int>& counts, double expected) {
    double chi2 = 0.0;
    for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
    return chi2;
  };
  // 255 degrees of freedom: mean 255, sd 22.6; P(chi2 > 400) < 1e-7.
  EXPECT_LT(chi_square(bins, n / 256.0), 400.0);
  // Each bit is 1 with probability 1/2: sd sqrt(n) / 2.
  for (int b = 0; b < 64; ++b) {
    EXPECT_NEAR(bit_ones[b], n / 2.0, 5.0 * std::sqrt(n) / 2.0) << "bit " << b;
  }
  // Neighbouring positions are independent: (top nibble of i, of i + 1) is
  // uniform over 256 cells, same bound.
  EXPECT_LT(chi_square(pairs, (n - 1) / 256.0), 400.0);
}

TEST(CounterRngTest, UniformIsInUnitIntervalWithMeanOneHalf) {
  const int n = TestCount();
  CounterRng rng(Key(), 0);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
}

TEST(CounterRngTest, NormalFollowsTheStandardNormalDistribution) {
  const int n = TestCount();
  std::vector<double> draws(n);
  double sum = 0.0, sum_sq = 0.0;
  int beyond_edge = 0;
  for (int i = 0; i < n; ++i) {
    // One short stream per position, as the depth noise model draws them.
    CounterRng rng(Key(), static_cast<uint64_t>(i) << 8);
    const double x = rng.Normal();
    ASSERT_TRUE(std::isfinite(x));
    draws[i] = x;
    sum += x;
    sum_sq += x * x;
    beyond_edge += std::abs(x) > 3.6541528853610088;
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  // Var of x^2 is 2 for N(0, 1).
  EXPECT_NEAR(sum_sq / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  // The tail path: P(|x| > r) = 2.58e-4 for the base edge r.
  const double p_tail = std::erfc(3.6541528853610088 / std::sqrt(2.0));
  EXPECT_NEAR(beyond_edge, n * p_tail, 5.0 * std::sqrt(n * p_tail) + 1.0);
  // Kolmogorov-Smirnov: P(sqrt(n) D > 2.6) < 1e-5.
  std::sort(draws.begin(), draws.end());
  double d = 0.0;
  for (int i = 0; i < n; ++i) {
    const double cdf = 0.5 * std::erfc(-draws[i] / std::sqrt(2.0));
    d = std::max({d, cdf - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - cdf});
  }
  EXPECT_LT(std::sqrt(n) * d, 2.6);
}

TEST(CounterRngTest, ZigguratLayersHaveEqualAreaAndCoverTheCurve) {
  const internal::ZigguratTables& t = internal::NormalZiggurat();
  const double area = t.x[1] * (t.f[2] - t.f[1]);
  for (int i = 1; i < 256; ++i) {
    EXPECT_GT(t.x[i], t.x[i + 1]) << "layer " << i;
    EXPECT_NEAR(t.x[i] * (t.f[i + 1] - t.f[i]), area, 1e-9) << "layer " << i;
  }
  // The base layer: the rectangle below f(r) out to r plus the tail beyond r.
  const double r = t.x[1];
  const double tail = std::sqrt(M_PI / 2.0) * std::erfc(r / std::sqrt(2.0));
  EXPECT_NEAR(r * t.f[1] + tail, area, 1e-9);
  // The top layer reaches the peak of the curve.
  EXPECT_NEAR(t.x[255] * (1.0 - t.f[255]), area, 1e-9);
}

}  // namespace
}  // namespace stowsim
