// The filtered derivative estimator (control/derivative.hpp) against the continuous-time filter
// wf^2 / (s^2 + 2 zeta wf s + wf^2) it discretises: the response to a step ramped in over one
// period (first-order hold) equals the analytic one at every update; on a ramp the estimates are
// exact, on a quadratic exact up to the filter's delay 2 zeta / wf in the limit T -> 0; at rest
// they are zero.
#include "quadmc/control/derivative.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "support/tolerance.hpp"

namespace quadmc::control {
namespace {

using test::tol;
namespace tl = test::tolerance;

Eigen::Vector3d axes(double x) {
  return {x, -2.0 * x, 0.5 * x};  // three axes, scaled, must be filtered independently
}

// Critically damped filter (zeta = 1): unit-step response and its integral (the ramp response).
double step_response(double w, double t) {
  return t <= 0.0 ? 0.0 : 1.0 - (1.0 + w * t) * std::exp(-w * t);
}
double ramp_response(double w, double t) {
  return t <= 0.0 ? 0.0 : t - 2.0 / w + (2.0 / w + t) * std::exp(-w * t);
}

TEST(DerivativeFilter, StepRampedOverOnePeriodMatchesTheAnalyticResponse) {
  const double w = 50.0, T = 0.01;
  const DerivativeFilter d = discretise_derivative_filter(w, 1.0, T);
  FilterState s = filter_at_rest(axes(0.0));
  Eigen::Vector3d prev = axes(0.0);
  for (int n = 1; n <= 60; ++n) {
    const Eigen::Vector3d in = axes(1.0);  // input goes 0 -> 1 linearly over [0, T], then holds
    s = filter_step(d, s, prev, in);
    prev = in;
    const double t = n * T;
    // Input = (ramp(t) - ramp(t - T)) / T, so the output is the same combination of responses.
    const double f = (ramp_response(w, t) - ramp_response(w, t - T)) / T;
    const double fd = (step_response(w, t) - step_response(w, t - T)) / T;
    for (int k = 0; k < 3; ++k) {
      const double scale = axes(1.0)[k];
      EXPECT_NEAR(s.value[k], scale * f, tol(tl::kFilteredDerivative)) << "n = " << n;
      EXPECT_NEAR(s.rate[k], scale * fd, tol(tl::kFilteredDerivative) * w) << "n = " << n;
    }
  }
  // It settles on the input with zero derivative estimates, and never overshoots (zeta = 1).
  EXPECT_NEAR(s.value.x(), 1.0, tol(tl::kFilteredDerivative));
  EXPECT_NEAR(filter_second_derivative(d, s, prev).x(), 0.0, tol(tl::kFilteredDerivative) * w * w);
}

// Steady state on x(t) = c0 + c1 t + c2 t^2 after 3 s (the start transient has decayed by
// exp(-zeta wf 3 s)); returns {f' - x'(t - 2 zeta/wf), f'' - x''} of axis 0 at the last update.
std::array<double, 2> quadratic_errors(double c1, double c2, double w, double zeta, double T) {
  const DerivativeFilter d = discretise_derivative_filter(w, zeta, T);
  auto x = [&](double t) { return 0.3 + c1 * t + c2 * t * t; };
  FilterState s = filter_at_rest(axes(x(0.0)));
  Eigen::Vector3d prev = axes(x(0.0));
  const int n_end = static_cast<int>(std::lround(3.0 / T));
  for (int n = 1; n <= n_end; ++n) {
    const Eigen::Vector3d in = axes(x(n * T));
    s = filter_step(d, s, prev, in);
    prev = in;
  }
  const double t = n_end * T;
  // sF(s) x = x' - (2 zeta / wf) x'' for a quadratic, s^2 F(s) x = x''.
  return {s.rate.x() - (c1 + 2.0 * c2 * (t - 2.0 * zeta / w)),
          filter_second_derivative(d, s, prev).x() - 2.0 * c2};
}

TEST(DerivativeFilter, RampGivesItsExactDerivativeAndZeroSecondDerivative) {
  // The first-order hold is exact for a linear input: f' = c1, f'' = 0 to round-off.
  for (const double zeta : {1.0, 0.7071}) {
    for (const double w : {20.0, 50.0, 150.0}) {
      const auto e = quadratic_errors(-0.7, 0.0, w, zeta, 0.01);
      EXPECT_NEAR(e[0], 0.0, tol(tl::kFilteredDerivative)) << "zeta " << zeta << " wf " << w;
      EXPECT_NEAR(e[1], 0.0, tol(tl::kFilteredDerivative) * w) << "zeta " << zeta << " wf " << w;
    }
  }
}

TEST(DerivativeFilter, QuadraticGivesExactDerivativesInTheLimitOfAShortPeriod) {
  // Between updates the input is the chord of the parabola: x + c2 s (T - s), a T-periodic
  // error of harmonics c2 T^2 / (pi k)^2 at 2 pi k / T, which the filter passes with gain
  // ~wf^2/Omega_k (f') and ~wf^2 (f''). So |f' error| <= c2 T^3 wf^2 / 50 and
  // |f'' error| <= c2 (wf T)^2 / 6: both vanish as T -> 0 (tested at T and T/4).
  const double c2 = 1.1;
  for (const double w : {20.0, 50.0, 150.0}) {
    for (const double T : {0.01, 0.0025}) {
      const auto e = quadratic_errors(-0.7, c2, w, 1.0, T);
      EXPECT_LE(std::abs(e[0]), c2 * T * T * T * w * w / 50.0) << "wf " << w << " T " << T;
      EXPECT_LE(std::abs(e[1]), c2 * w * w * T * T / 6.0) << "wf " << w << " T " << T;
    }
  }
}

TEST(DerivativeFilter, AtRestEstimatesAreZero) {
  const DerivativeFilter d = discretise_derivative_filter(50.0, 1.0, 0.01);
  const Eigen::Vector3d v{1.5, -0.2, 3.0};
  FilterState s = filter_at_rest(v);
  EXPECT_EQ(s.rate.norm(), 0.0);
  EXPECT_EQ(filter_second_derivative(d, s, v).norm(), 0.0);
  s = filter_step(d, s, v, v);  // a constant input leaves it at rest (to round-off)
  EXPECT_NEAR((s.value - v).norm(), 0.0, tol(tl::kRoundOff));
  EXPECT_NEAR(s.rate.norm(), 0.0, tol(tl::kRoundOff));
}

TEST(DerivativeFilter, RejectsNonPositiveParameters) {
  EXPECT_THROW(discretise_derivative_filter(0.0, 1.0, 0.01), std::invalid_argument);
  EXPECT_THROW(discretise_derivative_filter(50.0, -1.0, 0.01), std::invalid_argument);
  EXPECT_THROW(discretise_derivative_filter(50.0, 1.0, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace quadmc::control
