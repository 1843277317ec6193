#include "quadmc/random/distributions.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "support/tolerance.hpp"

namespace quadmc::random {
namespace {

using test::tol;
namespace tl = test::tolerance;

// Reference quantiles: scipy.special.ndtri (Cephes, an independent implementation).
TEST(NormalQuantile, MatchesAnIndependentImplementation) {
  const std::pair<double, double> ref[] = {
      {1e-300, -37.0470962993612}, {1e-20, -9.262340089798409},
      {1e-10, -6.361340902404056}, {1e-05, -4.264890793922825},
      {0.01, -2.3263478740408408}, {0.075, -1.4395314709384563},
      {0.2, -0.8416212335729142},  {0.5, 0.0},
      {0.7, 0.5244005127080407},   {0.925, 1.4395314709384563},
      {0.99, 2.3263478740408408},  {0.9999999999, 6.361340889697422}};
  for (const auto& [p, z] : ref)
    EXPECT_NEAR(normal_quantile(p), z, tol(tl::kQuantileRelative) * std::max(1.0, std::fabs(z)))
        << p;
}

TEST(NormalQuantile, InvertsTheCdfAndHandlesTheEnds) {
  // Through the tail that keeps relative precision: Phi(z) for z <= 0, 1 - Phi(z) for z > 0.
  for (double z = -30.0; z <= 30.0; z += 0.25) {
    const double back = z <= 0 ? normal_quantile(normal_cdf(z)) : -normal_quantile(normal_ccdf(z));
    EXPECT_NEAR(back, z, tol(tl::kQuantileInverse) * std::max(1.0, std::fabs(z))) << z;
  }
  EXPECT_EQ(normal_quantile(0.0), -kInf);
  EXPECT_EQ(normal_quantile(1.0), kInf);
  EXPECT_TRUE(std::isnan(normal_quantile(-0.1)));
  EXPECT_TRUE(std::isnan(normal_quantile(1.1)));
  // Symmetry Phi^-1(1-p) = -Phi^-1(p) on exactly representable pairs.
  for (double p : {0.25, 0.125, 0.03125, 0.4375})
    EXPECT_EQ(normal_quantile(1 - p), -normal_quantile(p));
}

TEST(Distributions, KnownAnswersForAFixedSeed) {
  // Committed values of this algorithm (Philox stream -> uniform_open -> inverse CDF); a change
  // here is a results-format version change (docs/studies.md).
  Stream s(20261213, 7, Purpose::test);
  const Distribution d[] = {Uniform{2.0, 4.0},          Normal{1.0, 0.5, -kInf, kInf},
                            Normal{0.0, 1.0, 1.0, 2.0}, LogNormal{0.0, 0.25},
                            Choice{{1.0, 2.0, 1.0}},    IntegerUniform{-3, 3}};
  std::vector<double> got;
  for (int round = 0; round < 2; ++round)
    for (const auto& x : d) got.push_back(sample(x, s));
  // Cross-check when committed: numpy.random.Philox (4x64-10, same key and counters) with
  // scipy.special.ndtri for the inverse CDF reproduces all twelve values to within 1 ulp.
  const std::vector<double> expected = {
      2.5344019131960027, 0.43973822369326887, 1.0864903496275768, 1.1492375858508754,  1, 1,
      3.2556578067420938, 1.6628317038193514,  1.7064861686789237, 0.98735107222310148, 1, 0};
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], expected[i]) << i;
}

// Moments of n draws against theory, within 5 standard errors.
struct Moments {
  double mean = 0, var = 0;
};
Moments moments(const Distribution& d, int n, std::uint64_t seed) {
  Stream s(seed, 0, Purpose::test);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = sample(d, s);
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  return {mean, sum2 / n - mean * mean};
}

TEST(Distributions, UniformAndNormalMoments) {
  const int n = 100000;
  auto u = moments(Uniform{-1.0, 3.0}, n, 1);
  EXPECT_NEAR(u.mean, 1.0, 5 * std::sqrt(16.0 / 12 / n));
  EXPECT_NEAR(u.var, 16.0 / 12, 5 * 16.0 * std::sqrt(1.0 / 180 / n));
  auto z = moments(Normal{2.0, 3.0}, n, 2);
  EXPECT_NEAR(z.mean, 2.0, 5 * 3.0 / std::sqrt(n));
  EXPECT_NEAR(z.var, 9.0, 5 * 9.0 * std::sqrt(2.0 / n));
}

// Truncated normal: mean mu + sigma (phi(a) - phi(b)) / Z, variance from the standard formula.
void check_truncated(double mean, double sd, double lo, double hi, std::uint64_t seed) {
  const Normal d{mean, sd, lo, hi};
  const double a = (lo - mean) / sd, b = (hi - mean) / sd;
  auto phi = [](double x) {
    return std::isfinite(x) ? std::exp(-0.5 * x * x) / std::sqrt(2 * std::numbers::pi) : 0.0;
  };
  auto xphi = [&](double x) { return std::isfinite(x) ? x * phi(x) : 0.0; };
  const double Z = a > 0 ? normal_ccdf(a) - normal_ccdf(b) : normal_cdf(b) - normal_cdf(a);
  const double m = (phi(a) - phi(b)) / Z;
  const double v = 1 + (xphi(a) - xphi(b)) / Z - m * m;
  const int n = 100000;
  Stream s(seed, 0, Purpose::test);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = d.quantile(s.uniform_open());
    ASSERT_GE(x, lo);
    ASSERT_LE(x, hi);
    sum += x;
    sum2 += x * x;
  }
  const double mu = sum / n, var = sum2 / n - mu * mu;
  EXPECT_NEAR(mu, mean + sd * m, 5 * sd * std::sqrt(v / n)) << lo << " " << hi;
  EXPECT_NEAR(var, sd * sd * v, 5 * sd * sd * v * std::sqrt(2.0 / n)) << lo << " " << hi;
}

TEST(Distributions, TruncatedNormalMomentsMatchTheory) {
  check_truncated(0.0, 1.0, -1.0, 2.0, 3);
  check_truncated(5.0, 2.0, 5.0, kInf, 4);    // half-normal
  check_truncated(0.0, 1.0, 6.0, 7.0, 5);     // far upper tail: mirrored inversion
  check_truncated(0.0, 1.0, -kInf, -5.0, 6);  // far lower tail
}

TEST(Distributions, LogNormalMomentsMatchTheory) {
  const double mu = 0.3, sigma = 0.4;
  const double mean = std::exp(mu + sigma * sigma / 2),
               var = (std::exp(sigma * sigma) - 1) * mean * mean;
  auto l = moments(LogNormal{mu, sigma}, 200000, 7);
  EXPECT_NEAR(l.mean, mean, 5 * std::sqrt(var / 200000));
  // Median exp(mu): quantile at 1/2 is exact.
  EXPECT_DOUBLE_EQ((LogNormal{mu, sigma}.quantile(0.5)), std::exp(mu));
}

TEST(Distributions, ChoiceAndIntegerFrequenciesMatchWeights) {
  const Choice c{{1.0, 0.0, 3.0}};
  const IntegerUniform iu{-2, 2};
  const int n = 80000;
  std::vector<int> hc(3, 0), hi(5, 0);
  Stream s(8, 0, Purpose::test);
  for (int i = 0; i < n; ++i) {
    ++hc[c.index(s.uniform_open())];
    const auto k = iu.value(s.uniform_open());
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    ++hi[k + 2];
  }
  EXPECT_EQ(hc[1], 0);  // zero weight is never chosen
  const double p0 = 0.25;
  EXPECT_NEAR(hc[0], n * p0, 5 * std::sqrt(n * p0 * (1 - p0)));
  for (int h : hi) EXPECT_NEAR(h, n / 5.0, 5 * std::sqrt(n * 0.2 * 0.8));
  // Ends of the unit interval map to the first and last admissible values.
  EXPECT_EQ(c.index(0.0), 0u);
  EXPECT_EQ(c.index(1.0), 2u);
  EXPECT_EQ(iu.value(0.0), -2);
  EXPECT_EQ(iu.value(1.0), 2);
}

TEST(Distributions, QuantilesAreMonotone) {
  const Distribution d[] = {Uniform{0, 1},   Normal{0, 1, -kInf, kInf}, Normal{0, 1, -0.5, 3},
                            LogNormal{0, 1}, Choice{{1, 1, 1}},         IntegerUniform{0, 9}};
  for (const auto& x : d) {
    double prev = -kInf;
    for (int i = 1; i < 1000; ++i) {
      const double q = quantile(x, i / 1000.0);
      EXPECT_GE(q, prev);
      prev = q;
    }
  }
}

}  // namespace
}  // namespace quadmc::random

namespace quadmc::random {
namespace {

TEST(Distributions, SupportIsTheHullOfAttainableValues) {
  EXPECT_EQ(support(Uniform{1, 2}).lo, 1.0);
  EXPECT_EQ(support(Normal{0, 1, -kInf, 3}).lo, -kInf);
  EXPECT_EQ(support(Normal{0, 1, -kInf, 3}).hi, 3.0);
  EXPECT_EQ(support(Normal{5, 0, 0, 1}).hi, 5.0);  // degenerate: the mean
  EXPECT_GT(support(LogNormal{0, 1}).lo, 0.0);
  EXPECT_EQ(support(Choice{{1, 1, 1}}).hi, 2.0);
  EXPECT_EQ(support(IntegerUniform{-4, 9}).lo, -4.0);
  // Quantiles at the extreme uniforms stay inside the support.
  for (const Distribution& d : {Distribution{Normal{0, 1, -1, 2}}, Distribution{LogNormal{0, 3}}}) {
    for (double u : {0x1.0p-54, 0x1.fffffffffffffp-1}) {
      const double x = quantile(d, u);
      EXPECT_GE(x, support(d).lo);
      EXPECT_LE(x, support(d).hi);
      EXPECT_TRUE(std::isfinite(x));
    }
  }
}

}  // namespace
}  // namespace quadmc::random
