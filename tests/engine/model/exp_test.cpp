// model::exp and model::expm1 (quadmc/model/exp.hpp), the Dryden filter's transition and noise
// gains: accurate against long double expl and expm1l over their whole range and where the filter
// uses them, C99's special values, and the same bits in every lane whatever the number of lanes
// (the lockstep kernels' widths run the same lanes).
#include "quadmc/model/exp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "support/tolerance.hpp"
#include "support/ulps.hpp"

namespace quadmc::model {
namespace {

// QUADMC_TOL_SCALE < 1 tightens them (to see the real residuals); nothing loosens them.
const double kExpUlps = test::tol_strict(test::tolerance::kExpUlps);
const double kExpm1Ulps = test::tol_strict(test::tolerance::kExpm1Ulps);
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using test::same_bits;
using test::ulps;

struct Worst {
  long double exp = 0, expm1 = 0;
  double exp_at = 0, expm1_at = 0;
};

// The largest errors of exp and expm1 over n arguments x = sign * 10^u, u uniform in
// [lo_decade, hi_decade] (both signs when sign is 0).
Worst worst_error(double lo_decade, double hi_decade, int sign, int n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(lo_decade, hi_decade);
  std::bernoulli_distribution coin;
  Worst w;
  for (int i = 0; i < n; ++i) {
    const double s = sign != 0 ? sign : (coin(g) ? 1.0 : -1.0);
    const double x = s * std::pow(10.0, u(g));
    const long double xl = x;
    const long double e = ulps(exp(x), std::exp(xl)), m = ulps(expm1(x), std::expm1(xl));
    if (!(e <= w.exp)) w.exp = e, w.exp_at = x;
    if (!(m <= w.expm1)) w.expm1 = m, w.expm1_at = x;
  }
  return w;
}

TEST(Exp, WithinAboutAnUlpOfTheCorrectlyRoundedValueOverTheWholeRange) {
  // |x| from 1e-300 to 700: results from 1e-304 to 1e304, all normal.
  const Worst w = worst_error(-300.0, std::log10(700.0), 0, 400000, 1);
  EXPECT_LE(w.exp, kExpUlps) << "exp at x = " << w.exp_at;
  EXPECT_LE(w.expm1, kExpm1Ulps) << "expm1 at x = " << w.expm1_at;
  EXPECT_GT(w.exp, 0.5) << "no exp of 400000 off by more than half an ulp: is expl the "
                           "reference, or exp itself?";
}

TEST(Exp, WithinAboutAnUlpWhereTheDrydenFilterUsesIt) {
  // -dt / tau and -2 dt / tau: dt = 1 ms, tau = L / V from about 1e-3 s (a diverging flight) to
  // 1e4 s (500 m of scale length at the minimum airspeed): arguments from -2 to -1e-7, and
  // around expm1's series edge at |x| = 1.
  const Worst w = worst_error(-7.0, std::log10(2.0), -1, 200000, 2);
  EXPECT_LE(w.exp, kExpUlps) << "exp at x = " << w.exp_at;
  EXPECT_LE(w.expm1, kExpm1Ulps) << "expm1 at x = " << w.expm1_at;
  const Worst edge = worst_error(std::log10(0.7), std::log10(1.4), 0, 100000, 3);
  EXPECT_LE(edge.expm1, kExpm1Ulps) << "expm1 at x = " << edge.expm1_at;
  // What the filter's output depends on: sqrt(-expm1(-2 dt / tau)) is not 0 for tiny steps.
  EXPECT_GT(std::sqrt(-expm1(-2e-12)), 0.0);
  EXPECT_EQ(expm1(1e-300), 1e-300);  // e^x - 1 = x to the last bit for tiny x
  EXPECT_EQ(expm1(-1e-300), -1e-300);
}

TEST(Exp, ExactAndSpecialValuesAreC99s) {
  EXPECT_EQ(exp(0.0), 1.0);
  EXPECT_TRUE(same_bits(expm1(0.0), 0.0));
  EXPECT_TRUE(same_bits(expm1(-0.0), -0.0));
  EXPECT_EQ(exp(-0.0), 1.0);
  EXPECT_EQ(exp(kInf), kInf);
  EXPECT_EQ(exp(-kInf), 0.0);
  EXPECT_EQ(expm1(kInf), kInf);
  EXPECT_EQ(expm1(-kInf), -1.0);
  EXPECT_TRUE(std::isnan(exp(kNaN)));
  EXPECT_TRUE(std::isnan(expm1(kNaN)));
  // Past 704 (glibc's exp and expm1): overflow, underflow into the subnormals, -1.
  EXPECT_EQ(exp(710.0), kInf);
  EXPECT_EQ(exp(-746.0), 0.0);
  EXPECT_EQ(exp(-740.0), std::exp(-740.0));
  EXPECT_EQ(expm1(-800.0), -1.0);
  EXPECT_EQ(exp(705.0), std::exp(705.0));
  // At the edges of the fast path and of the series.
  for (const double x :
       {704.0, -704.0, 1.0, -1.0, std::nextafter(1.0, 2.0), std::nextafter(-1.0, -2.0)}) {
    const long double xl = x;
    EXPECT_LE(ulps(exp(x), std::exp(xl)), kExpUlps) << x;
    EXPECT_LE(ulps(expm1(x), std::expm1(xl)), kExpm1Ulps) << x;
  }
}

TEST(Exp, EveryLaneGivesTheBitsOfOneLaneWhateverTheNumberOfLanes) {
  // Ordinary lanes beside special ones and both sides of the series' edge (each lane computes
  // both forms and keeps one; the special ones are fixed up after).
  const double x[8] = {-2e-5, 1.3, -0.9, kNaN, 800.0, -1e-300, -3.5, -kInf};
  double e1[8], m1[8];
  for (int i = 0; i < 8; ++i) e1[i] = exp(x[i]), m1[i] = expm1(x[i]);
  double e2[8], e4[8], e8[8], m2[8], m4[8], m8[8];
  for (int i = 0; i < 8; i += 2) exp_lanes<2>(x + i, e2 + i), expm1_lanes<2>(x + i, m2 + i);
  for (int i = 0; i < 8; i += 4) exp_lanes<4>(x + i, e4 + i), expm1_lanes<4>(x + i, m4 + i);
  exp_lanes<8>(x, e8);
  expm1_lanes<8>(x, m8);
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(same_bits(e1[i], e2[i]) && same_bits(e1[i], e4[i]) && same_bits(e1[i], e8[i]))
        << "exp, lane " << i;
    EXPECT_TRUE(same_bits(m1[i], m2[i]) && same_bits(m1[i], m4[i]) && same_bits(m1[i], m8[i]))
        << "expm1, lane " << i;
  }
}

}  // namespace
}  // namespace quadmc::model
