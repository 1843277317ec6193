#pragma once
// The one place test tolerances live (MuJoCo's test/fixture.h). Each tolerance says why it is
// what it is. Set QUADMC_TOL_SCALE (e.g. 1e-6) in the environment to shrink every tolerance and
// see the real residuals in the failure messages.

#include <cstdlib>
#include <string>

namespace quadmc::test {

inline double tol_scale() {
  static const double s = [] {
    const char* env = std::getenv("QUADMC_TOL_SCALE");
    return env ? std::strtod(env, nullptr) : 1.0;
  }();
  return s;
}

// A named tolerance, scaled by QUADMC_TOL_SCALE.
inline double tol(double base) {
  return base * tol_scale();
}

namespace tolerance {

// --- round-off ------------------------------------------------------------------------------
// Two algebraically equal formulas of O(1) quantities differ by a few ulps per operation;
// 1e-12 allows ~1e4 ulps of accumulated round-off at unit scale.
inline constexpr double kRoundOff = 1e-12;

// --- model (engine/src/model) ---------------------------------------------------------------

// --- control (engine/src/control) -----------------------------------------------------------

// --- flight (engine/src/flight) -------------------------------------------------------------

// --- study (engine/src/study) ---------------------------------------------------------------
// Normal quantile (AS 241, ~1e-16 relative) against scipy's ndtri (Cephes, also ~1e-16): both
// round-off limited; 1e-14 relative to max(1, |z|).
inline constexpr double kQuantileRelative = 1e-14;
// Phi^-1(Phi(z)) through erfc: erfc's ~1e-16 relative error moves z by ~1e-16 / |z|; 1e-13.
inline constexpr double kQuantileInverse = 1e-13;

// --- runner and io (engine/src/runner, engine/src/io) ---------------------------------------

}  // namespace tolerance
}  // namespace quadmc::test
