// Dryden turbulence (MIL-F-8785C low altitude), MODEL.md section 5: scale formulas, a fixed
// number of draws per step, and the statistics of long seeded series against the formulas.
#include "quadmc/model/turbulence.hpp"

#include <cmath>
#include <iostream>
#include <vector>

#include <gtest/gtest.h>

#include "support/tolerance.hpp"

namespace quadmc::model::turbulence {
namespace {

using test::tol;
using namespace test::tolerance;

TEST(Turbulence, ScalesAtHandComputedAltitudes) {
  Turbulence p;
  p.w20 = 10.0;
  // h = 100 ft: k = 0.177 + 0.0823 = 0.2593; L_u = 100 / k^1.2 = 505.169 ft = 153.976 m;
  // sigma_u / sigma_w = 1 / k^0.4 = 1.71584871; L_w = 100 ft = 30.48 m (tau at 10 m/s).
  const Scales s = scales(p, 30.48, 10.0);
  EXPECT_NEAR(s.sigma_w, 1.0, tol(kRoundOff));
  EXPECT_NEAR(s.sigma_u, 1.71584871, tol(kHandValue));
  EXPECT_EQ(s.sigma_u, s.sigma_v);
  EXPECT_NEAR(s.tau_u, 15.39756133, tol(kHandValue) * 15.4);
  EXPECT_NEAR(s.tau_w, 3.048, tol(kRoundOff));
  // Floors: below min_altitude (10 ft) and min_airspeed the scales stop changing.
  // At 10 ft: L_u = 75.639110 ft = 23.054801 m, sigma ratio 1.96297817.
  const Scales f = scales(p, 0.0, 0.0);
  EXPECT_NEAR(f.tau_u, 23.05480061 / p.min_airspeed, tol(kHandValue) * 23.1);
  EXPECT_NEAR(f.sigma_u, 1.96297817, tol(kHandValue));
  EXPECT_EQ(f.tau_w, scales(p, 1.0, 0.5).tau_w);
}

TEST(Turbulence, FixedNumberOfDrawsPerStepWhateverTheConditions) {
  const Turbulence p;
  random::Stream a(7, 3, random::Purpose::turbulence), b(7, 3, random::Purpose::turbulence);
  State sa, sb;
  for (int i = 0; i < 1000; ++i) {
    sa = step(sa, p, 1e-3, 1.0, 0.5, a);
    sb = step(sb, p, 2e-3, 40.0 + i, 15.0, b);
    ASSERT_EQ(a.words_drawn(), b.words_drawn());
  }
  // kNormalsPerStep normals per step, two normals per pair of 64-bit words (Box-Muller).
  EXPECT_EQ(a.words_drawn(), static_cast<std::uint64_t>(1000 * kNormalsPerStep));
}

TEST(Turbulence, InertialAxesFollowTheMeanWindDirection) {
  Wind w;
  w.turbulence.w20 = 10.0;
  State s;
  s.u = 1.0;
  w.direction = 0.0;
  const Eigen::Vector3d along = inertial(s, w, 30.48, 10.0);
  EXPECT_NEAR(along[0], 1.71584871, tol(kHandValue));
  EXPECT_EQ(along[1], 0.0);
  EXPECT_NEAR(along[2], 0.0, tol(kRoundOff));
  State lat;
  lat.v = 1.0;
  const Eigen::Vector3d side = inertial(lat, w, 30.48, 10.0);  // e_y x e_x = -e_z
  EXPECT_NEAR(side[2], -1.71584871, tol(kHandValue));
  State up;
  up.w2 = 1.0 / std::sqrt(3.0);  // output (1 - sqrt3) w1 + sqrt3 w2 = 1
  EXPECT_NEAR(inertial(up, w, 30.48, 10.0)[1], 1.0, tol(kRoundOff));
}

// Sample variance and autocorrelation of a series at given lags (in steps).
struct Stats {
  double var;
  std::vector<double> rho;
};
Stats stats_of(const std::vector<double>& x, const std::vector<int>& lags) {
  const size_t n = x.size();
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n);
  Stats s{var, {}};
  for (int L : lags) {
    double c = 0.0;
    for (size_t i = 0; i + L < n; ++i) c += (x[i] - mean) * (x[i + L] - mean);
    s.rho.push_back(c / static_cast<double>(n - L) / var);
  }
  return s;
}

void check_series(double dt, long n, std::uint64_t seed) {
  Turbulence p;
  p.w20 = 10.0;
  const double alt = 3.048, V = 76.2;  // tau_w = 3.048/76.2 = 0.04 s, tau_u = 0.30256 s
  const Scales sc = scales(p, alt, V);
  random::Stream rng(seed, 0, random::Purpose::test);
  State s = stationary_start(rng);
  std::vector<double> u(n), v(n), w(n);
  for (long i = 0; i < n; ++i) {
    s = step(s, p, dt, alt, V, rng);
    const Eigen::Vector3d c = components(s, p, alt, V);
    u[i] = c[0];
    v[i] = c[1];
    w[i] = c[2];
  }
  const int lu = static_cast<int>(std::lround(sc.tau_u / dt));
  const int lw = std::max(1, static_cast<int>(std::lround(sc.tau_w / dt)));
  const std::vector<int> lags_u{lu, 2 * lu};
  const std::vector<int> lags_w{lw, 2 * lw};
  for (const auto* series : {&u, &v}) {
    const Stats st = stats_of(*series, lags_u);
    EXPECT_NEAR(st.var / (sc.sigma_u * sc.sigma_u), 1.0, tol(kDrydenVariance)) << "dt " << dt;
    for (size_t k = 0; k < lags_u.size(); ++k) {
      EXPECT_NEAR(st.rho[k], std::exp(-lags_u[k] * dt / sc.tau_u), tol(kDrydenCorrelation))
          << "lag " << lags_u[k] << " dt " << dt;
    }
    // Correlation time from the first lag: tau = -lag / ln rho.
    std::cout << "[ dryden dt=" << dt << " ] u/v var ratio " << st.var / (sc.sigma_u * sc.sigma_u)
              << ", tau est " << -lags_u[0] * dt / std::log(st.rho[0]) << " vs " << sc.tau_u
              << "\n";
  }
  const Stats st = stats_of(w, lags_w);
  EXPECT_NEAR(st.var / (sc.sigma_w * sc.sigma_w), 1.0, tol(kDrydenVariance)) << "dt " << dt;
  for (size_t k = 0; k < lags_w.size(); ++k) {
    const double x = lags_w[k] * dt / sc.tau_w;
    EXPECT_NEAR(st.rho[k], (1.0 - x / 2) * std::exp(-x), tol(kDrydenCorrelation))
        << "lag " << lags_w[k] << " dt " << dt;
  }
  std::cout << "[ dryden dt=" << dt << " ] w var ratio " << st.var / (sc.sigma_w * sc.sigma_w)
            << ", rho(tau) " << st.rho[0] << " vs " << 0.5 * std::exp(-1.0) << ", rho(2 tau) "
            << st.rho[1] << " vs 0\n";
}

TEST(Turbulence, VarianceFollowsTheLocalScalesWhenConditionsChange) {
  // Altitude and airspeed change every step (climbing and speeding up): in unit-variance
  // coordinates the normalised output u / sigma_u(h) keeps unit variance throughout. The
  // discretisation is exact at any dt, so dt = 0.1 s buys a long series (T = 4e5 s, 60000 of the
  // longest tau_u) for a tight bound; sigma_u / sigma_w itself varies by 40 % over the climb.
  Turbulence p;
  random::Stream rng(23, 0, random::Purpose::test);
  State s = stationary_start(rng);
  const long n = 4'000'000;
  const double dt = 0.1;
  double su = 0.0, sw = 0.0;
  for (long i = 0; i < n; ++i) {
    const double h = 5.0 + 100.0 * (0.5 + 0.5 * std::sin(5e-5 * i));
    const double V = 60.0 + 20.0 * std::cos(7.5e-5 * i);
    s = step(s, p, dt, h, V, rng);
    const Eigen::Vector3d c = components(s, p, h, V);
    const Scales sc = scales(p, h, V);
    su += c[0] * c[0] / (sc.sigma_u * sc.sigma_u);
    sw += c[2] * c[2] / (sc.sigma_w * sc.sigma_w);
  }
  std::cout << "[ dryden varying ] normalised variance u " << su / n << ", w " << sw / n << "\n";
  EXPECT_NEAR(su / n, 1.0, tol(kDrydenVarianceVarying));
  EXPECT_NEAR(sw / n, 1.0, tol(kDrydenVarianceVarying));
}

TEST(Turbulence, VarianceAndCorrelationMatchTheDrydenFormulas) {
  // 2e4 s of turbulence: T / tau_u = 6.6e4.
  check_series(0.01, 2'000'000, 21);
}

TEST(Turbulence, DiscretisationIsExactAtCoarseSteps) {
  // With dt = tau_w the statistics are unchanged: an Euler-Maruyama update would be far off.
  check_series(0.04, 500'000, 22);
}

}  // namespace
}  // namespace quadmc::model::turbulence
