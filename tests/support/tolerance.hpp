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

// A tolerance QUADMC_TOL_SCALE may tighten but never loosen: regression (golden) checks, where a
// looser bound would let a changed result through unseen.
inline double tol_strict(double base) {
  const double s = tol_scale();
  return base * (s > 0.0 && s < 1.0 ? s : 1.0);
}

namespace tolerance {

// --- round-off ------------------------------------------------------------------------------
// Two algebraically equal formulas of O(1) quantities differ by a few ulps per operation;
// 1e-12 allows ~1e4 ulps of accumulated round-off at unit scale.
inline constexpr double kRoundOff = 1e-12;

// A sample mean compared with its exact expectation, in units of its standard deviation: 5 sd is
// a 1-in-1.7e6 miss for a correct generator (the seed is fixed, so it is a bound, not a flake).
inline constexpr double kStatistical5Sigma = 5.0;

// The trapezoid rule on exp(-6 t) at h = 1 ms: its relative error is h^2 f''/(12 f) = 3e-6;
// 1e-5 relative leaves a margin of 3 (metrics_test, windowed rms of a decaying step).
inline constexpr double kTrapezoidDecay = 1e-5;

// --- model (engine/src/model) ---------------------------------------------------------------
// Same physics by two formulations (body vs inertial frame, matrix inverses of inertia with
// condition ~2): round-off of O(100) intermediate terms, relative to the largest term.
inline constexpr double kIndependentFormulation = 1e-11;

// The production right-hand side (the kernel at width 1) against the independent reference model
// (tests/support/reference_model.hpp), each block's largest difference over (1 + its largest
// magnitude): the two associate and divide differently (reciprocals, std::pow against model::pow,
// Eigen's quaternion product) and cancel large motor terms (k_M/R (u0 - k_e w) of order 1e4).
// Measured: 1.0e-15 on rhs_test's random states (every configuration there); the margin 10x.
inline constexpr double kReferenceModel = 1e-14;
// Quantities integrated over many steps where RK4 is exact (free fall) or the state is an exact
// equilibrium (hover): round-off accumulated over ~1e4 steps, in metres or m/s.
inline constexpr double kAccumulatedRoundOff = 1e-9;
// Torque-free rigid body, RK4 at dt = 1 ms over 20 s with |Omega| ~ 4 rad/s: the local error
// (Omega dt)^5 ~ 1e-12 summed over 2e4 steps; relative drift of energy and |L| measured ~1e-11.
inline constexpr double kRigidBodyInvariantDrift = 1e-9;
// Growth rate of the intermediate-axis instability measured from the linear phase of a
// nonlinear run: the decaying mode and nonlinear terms bias it by a few per cent.
inline constexpr double kGrowthRate = 0.05;
// Gyroscopic precession vs its analytic harmonic solution, RK4 dt = 1 ms over one period
// (|lambda dt| ~ 3e-4): global error ~1e-14 of the amplitude; 1e-9 relative.
inline constexpr double kPrecession = 1e-9;
// RK4 order from error ratios at dt = 1, 0.5, 0.25 ms: a 4th-order method's ratio tends to 16;
// the stiff speed loop (|lambda dt| = 0.39 at 1 ms) is not yet asymptotic: measured 18.2, 16.9.
inline constexpr double kOrderRatio = 0.2;
// Dryden statistics from a seeded series of T / tau >= 5e4 correlation times: the sample variance
// has relative standard deviation sqrt(2 tau / T) <= 0.6 %, the sample autocorrelation at lag
// ~tau an absolute one <= 0.5 %; 3 % and 0.025 are 5 sigma.
inline constexpr double kDrydenVariance = 0.03;
inline constexpr double kDrydenCorrelation = 0.025;
// Filtered derivative (control/derivative.hpp) against its analytic continuous-time response: the
// first-order-hold discretisation is exact for a piecewise-linear input, so only the matrix
// exponential (Pade, ~1e-15 relative) and ~200 recursion steps of O(1)..O(wf^2) terms remain;
// 1e-9 (absolute, in the derivative's units) leaves a margin of ~1e3 over the measured residual.
inline constexpr double kFilteredDerivative = 1e-9;
// Acceptance bounds of a controlled flight in turbulence (docs/controller.md): the
// 95th percentile of the per-update rotor-speed command jump, and the airborne time mean of the
// fraction of motors at a voltage limit. 20 rad/s is three times the ~7 rad/s speed error the
// 3.5 V hover headroom absorbs (so only rare jumps saturate); 2 % bounds the time without control
// authority (the target for the study's median, take-off included). The same
// configuration (W20 4.95 m/s, the Fig. 4 gusts, full model) over four turbulence seeds with the
// CLI: filtered saturation_fraction 1.2-2.0 % with take-off (~0.4-1.2 % airborne),
// command_chatter 3.1-4.4 rad/s; raw 23-44 % and 36-51 rad/s: neither side near the bounds.
inline constexpr double kChatterJumpP95 = 20.0;
inline constexpr double kAirborneSaturation = 0.02;
// Quasi-steady current vs the sub-stepped L di/dt reference: the torque lags by L/R = 25 us
// after each voltage jump, so the speed error is bounded by |lambda| L/R ~ 1 % of the command
// step (measured 0.22 % at the 1 ms samples).
inline constexpr double kQuasiSteadyPeak = 0.01;
// ... and has decayed with the speed loop (exp(-lambda 10 ms) ~ 0.02) by the next command.
inline constexpr double kQuasiSteadySettled = 1e-3;
// Motor steady states reached after >60 time constants (0.5 s closed loop, 2 s open loop):
// residual ~1e-12 relative; 1e-10 relative.
inline constexpr double kMotorSteadyState = 1e-10;

// Hand-computed reference values quoted to 9 significant digits (the test says how).
inline constexpr double kHandValue = 1e-8;
// Euler angles back from a matrix: asin/atan2 amplify round-off by 1/cos(theta) <= ~70 for the
// |theta| <= 0.99 pi/2 tested.
inline constexpr double kEulerRoundTrip = 1e-9;
// Central difference (step 1e-3) of a function quadratic in its argument: truncation is 0, so
// only round-off eps/step ~ 1e-13 remains.
inline constexpr double kQuadraticCentralDifference = 1e-10;
// Central difference with h = 1e-6 of Euler angles of q(t): round-off eps/h ~ 1e-10 amplified by
// the angle extraction; truncation h^2 ~ 1e-12.
inline constexpr double kEulerRateDifference = 1e-6;
// Speed-loop pole from a central difference (h = 1e-3 rad/s) of the motor acceleration, which is
// quadratic in w: round-off of ~1e5 rad/s^2 terms over 2h, relative to |lambda| ~ 400.
inline constexpr double kPoleDifference = 1e-9;
// Motor acceleration at an exact equilibrium: round-off of O(1e5) rad/s^2 terms (k_M i / J_r).
inline constexpr double kMotorAccelRoundOff = 1e-9;
// The sub-stepped L di/dt reference at 0.1 us vs 0.2 us: RK4 error (h/tau_e)^4 ~ 1e-10 of the
// transients; measured 1e-9 rad/s.
inline constexpr double kSubStepReference = 1e-8;
// DOPRI5's global error over ~1.6 oscillator periods relative to its local tolerance.
inline constexpr double kGlobalOverLocalTolerance = 100.0;
// Renormalising the quaternion after one RK4 step moves it by RK4's |q| drift, O((Omega dt)^5).
inline constexpr double kRenormalisationShift = 1e-10;
// One RK4 step vs DOPRI5 with the speed loop excited by 3 rad/s: (|lambda| dt)^5/120 = 7.5e-5 of it
// (measured 2.5e-4 rad/s) ...
inline constexpr double kRk4SpeedLoopStepError = 5e-4;
// ... which reaches the other states only through the rotor-acceleration torque (measured 7e-8).
inline constexpr double kRk4SlowStateStepError = 1e-6;
// Dryden variance while altitude (5-105 m) and airspeed (40-80 m/s) change every step: tau_u up
// to 6.7 s over T = 4e5 s gives a relative standard deviation sqrt(2 tau / T) = 0.58 % of the
// variance (0.3 % of sigma); 5 sigma of u. Measured 1.0020 (u), 1.0031 (w).
inline constexpr double kDrydenVarianceVarying = 0.03;

// Turbulence recorded in a 1980 s hover (tests/engine/flight/turbulence_flight_test.cpp,
// tau_u = 0.39 s, tau_w = 0.053 s): the sample sigma has relative sd sqrt(2 tau / T) / 2 = 1 %
// (u, v; w: 0.4 %), the sample (auto)correlations an absolute sd ~1.5 sqrt(tau / T) = 2 % (w: 0.8
// %), the Welch bands (12 bins x 158 segments, u and v pooled; w: 1164 segments) a relative sd of
// ~2.3 % (w: 1.2 %, Hann-correlated bins). Each bound is 5 sd of u's (w's tolerances are half).
// An x2 on the velocity is a 100 % sigma error; a tau off by 2 moves the bands by 30-100 %.
inline constexpr double kDrydenFlightSigma = 0.05;
inline constexpr double kDrydenFlightCorrelation = 0.1;
inline constexpr double kDrydenFlightSpectrumUV = 0.12;
inline constexpr double kDrydenFlightSpectrumW = 0.06;

// --- control (engine/src/control) -----------------------------------------------------------
// Pole placement: eigenvalues of a 2x2/3x3 closed-loop matrix with O(10) entries, computed by
// Eigen's QR iteration; relative accuracy ~1e-13, 1e-9 leaves room for distinct-but-close poles.
inline constexpr double kPolePlacement = 1e-9;
// Central difference of an exactly quadratic function (w^2 ~ 5e4, step 1e-3): only round-off,
// ~1e-11 relative; 1e-7 relative.
inline constexpr double kQuadraticDifference = 1e-7;
// First and second divided differences at T = 10 ms of O(10) values: round-off up to
// ~1e-15 * 10 / T^2 ~ 1e-10.
inline constexpr double kSecondDifference = 1e-8;

// --- flight (engine/src/flight) -------------------------------------------------------------
// Closed-loop hover 10 s after take-off: the slowest pole (-2 rad/s, yaw) has decayed the
// take-off transient by e^-20; what is left is round-off, measured < 1e-10.
inline constexpr double kHoverEquilibrium = 1e-6;
// Velocity tracking of the paper manoeuvre after 6 s (RMS of |V - V_d|, m/s): the placed poles
// leave |s^3/P(s)| ~ 0.015 per axis at 1 rad/s, drag and the P-only vertical loop add a steady
// vertical error; measured 0.039 / 0.035 / 0.054 (simplified / C,G / full). 0.08 flags a loop
// that lags or rings, far below the 1 m/s command amplitude.
inline constexpr double kTrackingRms = 0.08;
// Hover at 1 m "within 2 cm by t = 5 s" (the hover acceptance bound, m); measured < 1e-4.
inline constexpr double kHoverAltitude = 0.02;
// Closed loop, RK4 at 1 ms vs DOPRI5 (rel 1e-10) over 7 s: RK4's error fed back through the
// controller; steps across a voltage-saturation kink are only first-order accurate, which
// dominates the rotor speeds at take-off. Measured 3.3e-6 m and 3.3e-2 rad/s (0.015 % of w_h).
inline constexpr double kRk4VsDopri5Position = 1e-5;   // m
inline constexpr double kRk4VsDopri5RotorSpeed = 0.1;  // rad/s

// A number docs/model.md prints rounded (Table I's e_k to 2 decimals, its decomposition's parts to
// 2-3 significant digits) lies within half a unit of its last printed digit of the value the test
// computes; the computation itself is bit-reproducible, so no other margin is needed.
inline constexpr double kPrintedHalfUnit = 0.5;

// Linear response of the closed loop to a small factor (tests/engine/flight/table1_test.cpp):
// rotor-speed differences of ~1 % of hover, so the second-order terms are ~1 % of the response.
// Measured 7.9e-4 (gyro + centripetal), so 4e-3 is a margin of 5; a mis-wired or doubled factor
// gives 40-100 %.
inline constexpr double kLinearResponse = 4e-3;

// model::pow (quadmc/model/pow.hpp) against long double powl (~1e-19 relative, so exact at this
// scale): its 128-entry tables hold correctly rounded values, the log is carried to ~2^-66 and
// p log x as a double-double, so what is left is the exp table's and the last rounding's half
// ulp each: measured at most 1.017 ulp over 2e6 random x in [1e-12, 1e12], p in [-4, 4] (1.004
// over the test's own 400000). A wrong table entry, a lost low part or a truncated polynomial
// gives 2 to 1e13 ulp.
inline constexpr double kPowUlps = 1.1;
// model::atan2 (quadmc/model/atan2.hpp) against long double atan2l: correctly rounded table
// entries as head + tail, the quotient and the reduced argument as double-doubles, the quadrant
// steps in double-double, so what is left is the last rounding's half ulp and a little: measured
// 0.526 ulp over the test's 400000 pairs, 0.548 over 3e6 in a one-off probe. A wrong table
// entry, a lost tail or a dropped series term gives 1 ulp or more.
inline constexpr double kAtan2Ulps = 0.6;
// model::exp (quadmc/model/exp.hpp) against long double expl: pow.hpp's e^y with y = x exact,
// so the exp table's and the last rounding's half ulp each: measured 0.999 ulp over 3e6
// arguments in a one-off probe (|x| from 1e-300 to 700, and near the filter's). A wrong table
// entry or a truncated polynomial gives 2 ulp or more.
inline constexpr double kExpUlps = 1.05;
// model::expm1 against expm1l: the series to x^19 / 19! for |x| <= 1 (Horner's roundings: measured
// 1.50 ulp, near x = -1), e^x - 1 beyond, where e^x's error of about an ulp of e^x is up to
// e / (e - 1) = 1.6 ulps of e^x - 1 just past x = 1: measured 1.98 ulp there (3e6 arguments in
// a one-off probe). A series cut at 1/14! gives ~1e4 ulp at |x| = 1, glibc's exp - 1 near 0 1e10.
inline constexpr double kExpm1Ulps = 2.1;
// The Euler pitch, asin v = atan2(v, sqrt(1 - v^2)): the rounding of 1 - v^2 and of its sqrt
// (a double near 1) moves the angle by up to about v sqrt(1 - v^2) / asin(v) ulp on top of
// atan2's own error: measured 1.225 ulp over the test's 400000 v (near 0, near +-1, uniform),
// 1.290 over 3e6 in a one-off probe (glibc's asin: 0.5).
inline constexpr double kAsinUlps = 1.35;

// --- study (engine/src/study) ---------------------------------------------------------------
// Normal quantile (AS 241, ~1e-16 relative) against scipy's ndtri (Cephes, also ~1e-16): both
// round-off limited; 1e-14 relative to max(1, |z|).
inline constexpr double kQuantileRelative = 1e-14;
// Phi^-1(Phi(z)) through erfc: erfc's ~1e-16 relative error moves z by ~1e-16 / |z|; 1e-13.
inline constexpr double kQuantileInverse = 1e-13;

// --- runner and io (engine/src/runner, engine/src/io) ---------------------------------------
// Golden paper-study metrics (results/paper-table1): bit-exact run to run on one toolchain
// (-ffp-contract=off, no -march=native), but another libm may round sin/cos/pow by an ulp; the
// stable closed loop keeps that near round-off over 25000 steps, so 1e-9 relative.
inline constexpr double kGoldenRelative = 1e-9;

// The trapezoid rule's error ratio between steps h and 2h on a quadratic integrand (metrics_test):
// exactly 4 but for the round-off of two small differences of O(1e4) integrals: measured
// 4.7e-11, so 1e-9 is a margin of 20 (an order other than 2 gives a ratio of 2 or 8).
inline constexpr double kTrapezoidErrorRatio = 1e-9;
// wrap_angle of x = +-(2 pi - 0.1): the rounding of 2 pi - 0.1 and of its remainder by 2 pi, a few
// ulps of 2 pi (8.9e-16 each): measured 3.6e-16, so 1e-15 is a margin of 2.8.
inline constexpr double kWrapAngle = 1e-15;
// A metric in degrees from acos or atan2 of exact O(1) inputs (max_tilt_deg 60, yaw_drift_deg
// -90): the library's half ulp of the radians times 180/pi: measured 7.1e-15 deg, so 1e-13 is a
// margin of 14.
inline constexpr double kMetricInDegrees = 1e-13;
// RMS altitude and position error over the hover window of a calm, steady hover (metrics_test):
// the placed poles leave round-off only once take-off has decayed; measured 1.9e-4 m for both,
// so 1e-3 is 5 times that, far below the 0.29 m of the climb the window excludes.
inline constexpr double kSteadyHoverRms = 1e-3;

}  // namespace tolerance
}  // namespace quadmc::test
