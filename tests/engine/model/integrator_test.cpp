// Generic integrators: exactness on polynomials, convergence order, DOPRI5 error control.
#include "quadmc/model/integrator.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

using test::tol;
using namespace test::tolerance;
using S1 = Eigen::Matrix<double, 1, 1>;
using S2 = Eigen::Matrix<double, 2, 1>;

TEST(Integrator, Rk4IsExactForCubicQuadrature) {
  // x' = 1 + t + t^2 + t^3: RK4 reduces to Simpson's rule, exact for cubics, in one big step.
  const auto f = [](double t, const S1&) { return S1{1 + t + t * t + t * t * t}; };
  const double h = 2.0;
  const S1 x = rk4_step(f, 0.0, S1{1.0}, h);
  EXPECT_NEAR(x[0], 1.0 + h + h * h / 2 + h * h * h / 3 + h * h * h * h / 4, tol(kRoundOff));
  // ... and not for quartics (the test can fail).
  const auto g = [](double t, const S1&) { return S1{t * t * t * t}; };
  EXPECT_GT(std::abs(rk4_step(g, 0.0, S1{0.0}, h)[0] - std::pow(h, 5) / 5), 0.1);
}

TEST(Integrator, Dopri5IsExactForQuarticQuadrature) {
  const auto f = [](double t, const S1&) { return S1{t * t * t * t}; };
  Dopri5Stats st;
  // Every accepted step is exact (5th-order quadrature), whatever the step sequence.
  const S1 x = dopri5_integrate(f, 0.0, 2.0, S1{0.0}, {}, &st);
  EXPECT_NEAR(x[0], 32.0 / 5, tol(kRoundOff));
  EXPECT_GT(st.accepted, 0);
}

// Harmonic oscillator x'' = -x, exact solution (cos t, -sin t).
S2 oscillator(double, const S2& x) {
  return S2{x[1], -x[0]};
}

TEST(Integrator, Rk4ConvergesAtFourthOrder) {
  const double T = 5.0;
  double prev = 0.0;
  for (int n : {50, 100, 200, 400}) {
    S2 x{1.0, 0.0};
    const double h = T / n;
    for (int i = 0; i < n; ++i) x = rk4_step(oscillator, i * h, x, h);
    const double err = (x - S2{std::cos(T), -std::sin(T)}).norm();
    if (prev > 0.0) {
      EXPECT_NEAR(prev / err, 16.0, tol(kOrderRatio) * 16.0 / test::tol_scale());
    }
    prev = err;
  }
}

TEST(Integrator, Dopri5MeetsItsToleranceAndTighterIsBetter) {
  const double T = 10.0;
  const S2 exact{std::cos(T), -std::sin(T)};
  double prev = 1.0;
  long prev_steps = 0;
  for (double rtol : {1e-6, 1e-8, 1e-10, 1e-12}) {
    Dopri5Options opt;
    opt.rel_tol = rtol;
    opt.abs_tol = rtol;
    Dopri5Stats st;
    const S2 x = dopri5_integrate(oscillator, 0.0, T, S2{1.0, 0.0}, opt, &st);
    const double err = (x - exact).norm();
    // Local error control: the global error over ~1.6 periods stays within a small multiple of
    // the tolerance.
    EXPECT_LT(err, tol(kGlobalOverLocalTolerance) * rtol) << "rtol " << rtol;
    EXPECT_LT(err, prev);
    EXPECT_GT(st.accepted, prev_steps);
    prev = err;
    prev_steps = st.accepted;
  }
}

TEST(Integrator, Dopri5EndsExactlyAtTheInterval) {
  // x' = 1: any step sequence must end at t1 exactly.
  const auto f = [](double, const S1&) { return S1{1.0}; };
  Dopri5Options opt;
  opt.initial_step = 0.3;
  EXPECT_NEAR(dopri5_integrate(f, 0.25, 1.0, S1{0.0}, opt)[0], 0.75, tol(kRoundOff));
}

TEST(Integrator, Dopri5ThrowsWithAReasonOnDivergence) {
  // x' = x^2 from 1 blows up at t = 1.
  const auto f = [](double, const S1& x) { return S1{x[0] * x[0]}; };
  EXPECT_THROW(dopri5_integrate(f, 0.0, 2.0, S1{1.0}), std::runtime_error);
}

}  // namespace
}  // namespace quadmc::model
