#pragma once
// Generic ODE integrators over any fixed-size Eigen vector State and any f(t, x) -> State:
// fixed-step classical RK4 (the engine's default, dt = 1 ms) and adaptive Dormand-Prince 5(4)
// with error control, used as a reference over an interval. Neither allocates.
// The model-specific step (quaternion renormalisation, w >= 0) is model::step in step.hpp.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadmc::model {

// One classical RK4 step of size h from (t, x).
template <class State, class F>
State rk4_step(F&& f, double t, const State& x, double h) {
  const State k1 = f(t, x);
  const State k2 = f(t + 0.5 * h, State(x + (0.5 * h) * k1));
  const State k3 = f(t + 0.5 * h, State(x + (0.5 * h) * k2));
  const State k4 = f(t + h, State(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

struct Dopri5Options {
  double rel_tol = 1e-10;
  double abs_tol = 1e-12;
  double initial_step = 0.0;  // s; 0: start from the whole interval (rejections shrink it)
  double min_step = 1e-14;    // s; a smaller accepted step means the problem is too stiff
  long max_steps = 10'000'000;
};

struct Dopri5Stats {
  long accepted = 0;
  long rejected = 0;
  long evaluations = 0;
};

// Integrate from t0 to t1 (> t0) with Dormand-Prince 5(4), local extrapolation (the 5th-order
// solution is propagated), FSAL, error norm = RMS of err_i / (abs_tol + rel_tol max(|x_i|,
// |x'_i|)). Throws std::runtime_error when the step would fall below min_step or max_steps is
// exceeded.
template <class State, class F>
State dopri5_integrate(F&& f, double t0, double t1, State x, const Dopri5Options& opt = {},
                       Dopri5Stats* stats = nullptr) {
  // Butcher tableau (Dormand & Prince 1980).
  constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                   a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                   a65 = -5103.0 / 18656;
  constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                   b6 = 11.0 / 84;
  // e = b (5th order) - b* (4th order).
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                   e6 = 22.0 / 525, e7 = -1.0 / 40;

  Dopri5Stats local;
  Dopri5Stats& st = stats ? *stats : local;
  double t = t0;
  double h = opt.initial_step > 0.0 ? opt.initial_step : (t1 - t0);
  State k1 = f(t, x);
  ++st.evaluations;
  long steps = 0;
  while (t < t1) {
    if (++steps > opt.max_steps) {
      throw std::runtime_error("dopri5: more than max_steps steps between t=" + std::to_string(t0) +
                               " and t=" + std::to_string(t1) +
                               " (tolerance too tight for the problem?)");
    }
    bool last = false;
    if (t + h >= t1) {
      h = t1 - t;
      last = true;
    }
    const State k2 = f(t + c2 * h, State(x + h * (a21 * k1)));
    const State k3 = f(t + c3 * h, State(x + h * (a31 * k1 + a32 * k2)));
    const State k4 = f(t + c4 * h, State(x + h * (a41 * k1 + a42 * k2 + a43 * k3)));
    const State k5 = f(t + c5 * h, State(x + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4)));
    const State k6 =
        f(t + h, State(x + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5)));
    const State xn = x + h * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    const State k7 = f(t + h, xn);
    st.evaluations += 6;
    const State err = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double sum = 0.0;
    for (int i = 0; i < err.size(); ++i) {
      const double sc = opt.abs_tol + opt.rel_tol * std::max(std::abs(x[i]), std::abs(xn[i]));
      const double r = err[i] / sc;
      sum += r * r;
    }
    const double en = std::sqrt(sum / static_cast<double>(err.size()));
    if (!std::isfinite(en)) {
      throw std::runtime_error("dopri5: non-finite error estimate at t=" + std::to_string(t) +
                               " (state diverged?)");
    }
    // Standard controller: safety 0.9, growth limited to [0.2, 5].
    const double fac = en == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(en, -0.2), 0.2, 5.0);
    if (en <= 1.0) {
      ++st.accepted;
      t = last ? t1 : t + h;
      x = xn;
      k1 = k7;
      if (last) break;
      h *= std::min(fac, 5.0);
    } else {
      ++st.rejected;
      h *= std::min(fac, 1.0);
    }
    if (h < opt.min_step) {
      throw std::runtime_error("dopri5: step " + std::to_string(h) + " s below min_step at t=" +
                               std::to_string(t) + " (stiff or discontinuous right-hand side?)");
    }
  }
  return x;
}

}  // namespace quadmc::model
