// model::pow (quadmc/model/pow.hpp), the x^p of the wind profile and the Dryden scales: accurate
// against long double powl, C99's special values, and the same bits in every lane whatever the
// number of lanes (the lockstep kernels' widths run the same lanes, kernel_test.cpp).
#include "quadmc/model/pow.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/tolerance.hpp"
#include "support/ulps.hpp"

namespace quadmc::model {
namespace {

// QUADMC_TOL_SCALE < 1 tightens it (to see the real residuals); nothing loosens it.
const double kPowUlps = test::tol_strict(test::tolerance::kPowUlps);
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using test::same_bits;
using test::ulps;

struct Worst {
  long double ulps = 0;
  double x = 0, p = 0;
};

// The largest error over n random x log-uniform in [lo, hi] and p uniform in [p_lo, p_hi], over
// the results that are normal doubles.
Worst worst_error(double lo, double hi, double p_lo, double p_hi, int n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> lx(std::log(lo), std::log(hi)), up(p_lo, p_hi);
  Worst w;
  for (int i = 0; i < n; ++i) {
    const double x = std::exp(lx(g)), p = up(g);
    const long double ref = std::pow(static_cast<long double>(x), static_cast<long double>(p));
    if (!(std::fabs(ref) >= 0x1p-1022L && std::fabs(ref) <= 0x1.fffffffffffffp1023L)) continue;
    const long double u = ulps(pow(x, p), ref);
    if (!(u <= w.ulps)) w = {u, x, p};
  }
  return w;
}

TEST(Pow, WithinAboutAnUlpOfTheCorrectlyRoundedPowerOverTwentyFourDecades) {
  const Worst w = worst_error(1e-12, 1e12, -4.0, 4.0, 400000, 1);
  EXPECT_LE(w.ulps, kPowUlps) << "at x = " << w.x << ", p = " << w.p;
  EXPECT_GT(w.ulps, 0.5) << "no result of 400000 off by more than half an ulp: is powl the "
                            "reference, or pow itself?";
}

TEST(Pow, WithinAboutAnUlpWhereTheWindProfileAndDrydenScalesUseIt) {
  // The profile: y / y0 from 1e-3 to 1e3, p from 0 to 1 (1/7 in the paper); Dryden: k in
  // [0.177, 1], p = 1.2 and 0.4.
  const Worst w = worst_error(1e-3, 1e3, 0.0, 1.0, 200000, 2);
  EXPECT_LE(w.ulps, kPowUlps) << "at x = " << w.x << ", p = " << w.p;
  for (const double p : {1.2, 0.4}) {
    long double worst = 0;
    for (int i = 0; i <= 10000; ++i) {
      const double k = 0.177 + 0.000823 * (0.1 * i);
      worst = std::max(worst, ulps(pow(k, p), std::pow(static_cast<long double>(k),
                                                       static_cast<long double>(p))));
    }
    EXPECT_LE(worst, kPowUlps) << "p = " << p;
  }
}

TEST(Pow, NearOverflowUnderflowAndForSubnormalArgumentsToo) {
  // p log x past 704, where 2^floor(m / 128) no longer fits the exponent field: ldexp.
  for (const auto& [x, p] : std::vector<std::pair<double, double>>{
           {1e300, 1.02}, {1e300, 1.027}, {1e-300, 1.02}, {2.0, 1023.9}, {0.5, 1021.5}}) {
    const long double ref = std::pow(static_cast<long double>(x), static_cast<long double>(p));
    EXPECT_LE(ulps(pow(x, p), ref), kPowUlps) << x << "^" << p << " = " << (double)ref;
  }
  // Results in the subnormal range: at most one subnormal ulp off (one rounding of an accurate
  // value, by ldexp).
  for (const auto& [x, p] :
       std::vector<std::pair<double, double>>{{1e-300, 1.05}, {0.5, 1060.3}, {1e-10, 32.0}}) {
    const long double ref = std::pow(static_cast<long double>(x), static_cast<long double>(p));
    ASSERT_LT(std::fabs(ref), 0x1p-1022L);
    EXPECT_LE(ulps(pow(x, p), ref), 1.0) << x << "^" << p;
  }
  // Subnormal x.
  for (const auto& [x, p] :
       std::vector<std::pair<double, double>>{{5e-320, 0.5}, {0x1p-1074, 0.01}, {3e-310, -0.3}}) {
    const long double ref = std::pow(static_cast<long double>(x), static_cast<long double>(p));
    EXPECT_LE(ulps(pow(x, p), ref), kPowUlps) << x << "^" << p;
  }
  EXPECT_EQ(pow(10.0, 400.0), kInf);
  EXPECT_EQ(pow(10.0, -400.0), 0.0);
  EXPECT_EQ(pow(0x1p-1074, 2.0), 0.0);
}

TEST(Pow, ExactAndSpecialValuesAreC99s) {
  for (const double p : {0.3, -2.0, 0.0, kInf, -kInf, kNaN}) EXPECT_EQ(pow(1.0, p), 1.0) << p;
  for (const double x : {0.0, 0.5, 7.0, kInf, kNaN}) EXPECT_EQ(pow(x, 0.0), 1.0) << x;
  EXPECT_EQ(pow(0.0, 0.3), 0.0);
  EXPECT_EQ(pow(0.0, -0.3), kInf);
  EXPECT_EQ(pow(kInf, 0.3), kInf);
  EXPECT_EQ(pow(kInf, -0.3), 0.0);
  EXPECT_EQ(pow(2.0, kInf), kInf);
  EXPECT_EQ(pow(0.5, kInf), 0.0);
  EXPECT_EQ(pow(2.0, -kInf), 0.0);
  EXPECT_EQ(pow(0.5, -kInf), kInf);
  EXPECT_TRUE(std::isnan(pow(kNaN, 0.5)));
  EXPECT_TRUE(std::isnan(pow(2.0, kNaN)));
  EXPECT_TRUE(std::isnan(pow(-1.0, 0.5)));  // no caller passes x < 0
}

TEST(Pow, EveryLaneGivesTheBitsOfOneLaneWhateverTheNumberOfLanes) {
  // Ordinary lanes beside special ones (the fast path is computed for all, then fixed up).
  const double x[8] = {0.37, 1e300, 12.5, 0.0, 1.0, 5e-320, 3.3, kNaN};
  const double p[8] = {0.14, 1.02, 0.4, 0.3, 0.7, 0.5, -1.2, 0.2};
  double one[8];
  for (int i = 0; i < 8; ++i) one[i] = pow(x[i], p[i]);
  double r2[8], r4[8], r8[8];
  for (int i = 0; i < 8; i += 2) pow_lanes<2>(x + i, p + i, r2 + i);
  for (int i = 0; i < 8; i += 4) pow_lanes<4>(x + i, p + i, r4 + i);
  pow_lanes<8>(x, p, r8);
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(same_bits(one[i], r2[i])) << "lane " << i;
    EXPECT_TRUE(same_bits(one[i], r4[i])) << "lane " << i;
    EXPECT_TRUE(same_bits(one[i], r8[i])) << "lane " << i;
  }
}

}  // namespace
}  // namespace quadmc::model
