// model::atan2 and the Euler angles built on it (quadmc/model/atan2.hpp): accurate against long
// double atan2l and asinl, C99's special values, and the same bits in every lane whatever the
// number of lanes (the lockstep kernels' widths run the same lanes, kernel_test.cpp).
#include "quadmc/model/atan2.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/tolerance.hpp"
#include "support/ulps.hpp"

namespace quadmc::model {
namespace {

// QUADMC_TOL_SCALE < 1 tightens them (to see the real residuals); nothing loosens them.
const double kAtan2Ulps = test::tol_strict(test::tolerance::kAtan2Ulps);
const double kAsinUlps = test::tol_strict(test::tolerance::kAsinUlps);
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using test::same_bits;
using test::ulps;

double atan2_of(double y, double x) {
  double r;
  atan2_lanes<1>(&y, &x, &r);
  return r;
}

double asin_of(double v) {
  const double zero = 0.0, one = 1.0;
  double gamma, theta, psi;
  euler_lanes<1>(&v, &zero, &one, &zero, &one, &gamma, &theta, &psi);
  return theta;
}

struct Worst {
  long double ulps = 0;
  double y = 0, x = 0;
};

// Random (y, x) of every sign, each of them log-uniform over `decades` around 1, and pairs with
// |y| near |x| (where the table's last entry and the swap meet) and near the axes.
Worst worst_atan2(int n, double decades, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> e(-decades, decades), u(-1.0, 1.0);
  Worst w;
  for (int i = 0; i < n; ++i) {
    double y = std::pow(10.0, e(g)), x = std::pow(10.0, e(g));
    if (i % 4 == 1) y = x * (1.0 + 1e-3 * u(g));
    if (i % 4 == 2) y = x * 1e-9 * std::abs(u(g));
    if (g() & 1) y = -y;
    if (g() & 1) x = -x;
    const long double ref = std::atan2(static_cast<long double>(y), static_cast<long double>(x));
    const long double d = ulps(atan2_of(y, x), ref);
    if (!(d <= w.ulps)) w = {d, y, x};
  }
  return w;
}

TEST(Atan2, WithinAboutHalfAnUlpOfTheCorrectlyRoundedAngle) {
  const Worst w = worst_atan2(400000, 12.0, 1);
  EXPECT_LE(w.ulps, kAtan2Ulps) << "at y = " << w.y << ", x = " << w.x;
  EXPECT_GT(w.ulps, 0.5) << "no result of 400000 off by more than half an ulp: is atan2l the "
                            "reference it should be?";
}

TEST(Atan2, AsinOfTheEulerPitchWithinAnUlpAndAThird) {
  std::mt19937_64 g(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-12.0, 0.0);
  long double worst = 0;
  double at = 0;
  for (int i = 0; i < 400000; ++i) {
    double v = u(g);
    if (i % 3 == 1) v = std::copysign(1.0 - std::pow(10.0, e(g)), v);  // near +-1
    if (i % 3 == 2) v = std::copysign(std::pow(10.0, 3.0 * e(g)), v);  // near 0
    const long double d = ulps(asin_of(v), std::asin(static_cast<long double>(v)));
    if (!(d <= worst)) worst = d, at = v;
  }
  EXPECT_LE(worst, kAsinUlps) << "at v = " << at;
  // The clamp, and the ends exactly.
  EXPECT_TRUE(same_bits(asin_of(1.0), std::asin(1.0)));
  EXPECT_TRUE(same_bits(asin_of(-1.0), std::asin(-1.0)));
  EXPECT_TRUE(same_bits(asin_of(1.0 + 1e-12), std::asin(1.0)));
  EXPECT_TRUE(same_bits(asin_of(-0.0), -0.0));
}

// C99 F.10.1.4 on every combination of signed zeros, infinities, NaN, subnormals and ordinary
// values: the same bits as glibc's atan2 (which is exact there), NaN for NaN.
TEST(Atan2, SpecialValuesAsC99) {
  const double v[] = {0.0, -0.0, 1.0, -1.0, 3e-310, -3e-310, kInf, -kInf, kNaN, 0x1p1023, -2.5};
  for (const double y : v) {
    for (const double x : v) {
      const double got = atan2_of(y, x), want = std::atan2(y, x);
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got)) << "atan2(" << y << ", " << x << ")";
      } else {
        EXPECT_TRUE(same_bits(got, want))
            << "atan2(" << y << ", " << x << ") = " << got << ", C99 " << want;
      }
    }
  }
}

// Every lane computes the same operations whatever the number of lanes: the same bits.
template <int B>
void check_lanes(const std::vector<double>& y, const std::vector<double>& x) {
  for (std::size_t i = 0; i + B <= y.size(); i += B) {
    double r[B];
    atan2_lanes<B>(&y[i], &x[i], r);
    for (int l = 0; l < B; ++l)
      ASSERT_TRUE(same_bits(r[l], atan2_of(y[i + l], x[i + l])))
          << B << " lanes, lane " << l << ": atan2(" << y[i + l] << ", " << x[i + l] << ")";
  }
}

TEST(Atan2, TheSameBitsInEveryLaneAtEveryWidth) {
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<double> y(4096), x(4096);
  for (std::size_t i = 0; i < y.size(); ++i) {
    y[i] = u(g);
    x[i] = i % 97 == 0 ? 0.0 : u(g);
    if (i % 101 == 0) y[i] = kNaN;  // a special lane among ordinary ones
  }
  check_lanes<2>(y, x);
  check_lanes<3>(y, x);
  check_lanes<4>(y, x);
  check_lanes<8>(y, x);
}

}  // namespace
}  // namespace quadmc::model
