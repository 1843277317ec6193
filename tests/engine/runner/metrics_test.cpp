#include "quadmc/runner/metrics.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "quadmc/flight/flight.hpp"
#include "support/tolerance.hpp"

namespace quadmc::runner {
namespace {

using flight::Outcome;
using flight::Status;
using flight::StepSample;
namespace tol = quadmc::test::tolerance;

// A synthetic flight on the grid t_i = i h, i = 0..n, with signals set by `fill`.
struct Synthetic {
  double h;
  int n;
  std::function<void(double t, StepSample&)> fill;
  double maneuver_start = 1e9;
};

void fly_synthetic(const Synthetic& s, std::initializer_list<flight::Observer*> obs) {
  for (int i = 0; i <= s.n; ++i) {
    StepSample x;
    x.t = i * s.h;
    x.maneuvering = x.t >= s.maneuver_start;
    s.fill(x.t, x);
    for (auto* o : obs) i == 0 ? o->on_start(x) : o->on_step(x);
  }
}

Outcome ok_outcome(double T) {
  return Outcome{Status::ok, T, 0, ""};
}

TEST(Metrics, SpecsAreCompleteAndNamedAsInTheIssue) {
  const auto& specs = metric_specs();
  ASSERT_EQ(specs.size(), kMetricCount);
  EXPECT_EQ(specs[e_rotor1].name, "e_rotor1");
  EXPECT_EQ(specs[e_rotor4].name, "e_rotor4");
  EXPECT_EQ(specs[energy_J].name, "energy_J");
  EXPECT_EQ(specs[failure_time].name, "failure_time");
  for (const auto& m : specs) {
    EXPECT_FALSE(m.units.empty()) << m.name;
    EXPECT_FALSE(m.definition.empty()) << m.name;
    EXPECT_EQ(metric_by_name(m.name), static_cast<std::size_t>(&m - specs.data()));
  }
  EXPECT_THROW(metric_by_name("e_rotor5"), std::invalid_argument);
}

TEST(Metrics, OwnIntegralsOfConstantsAreExact) {
  FlightConfig cfg;
  const Synthetic s{0.01, 200, [](double, StepSample& x) {
                      x.rotor_speed = {400, 400, 400, 400};
                      x.motor_voltage = {6, 6, 6, 6};
                      x.motor_current = {2, 2, 2, 2};
                      x.voltage_saturated = 1;
                      x.position = {0, 1, 0};
                    }};
  MetricsAccumulator m(cfg, nullptr);
  fly_synthetic(s, {&m});
  const auto v = m.finish(ok_outcome(2.0), Status::ok);
  const double tol_rel = quadmc::test::tol(tol::kRoundOff);
  EXPECT_NEAR(v[int_rotor_speed_sq], 4 * 400.0 * 400.0 * 2.0, tol_rel * 1.28e6);
  EXPECT_NEAR(v[energy_J], 4 * 12.0 * 2.0, tol_rel * 96);
  EXPECT_NEAR(v[saturation_fraction], 0.25, tol_rel);
  EXPECT_TRUE(std::isnan(v[failure_time]));
  // The reference's own difference metrics are exactly zero.
  for (std::size_t j = 0; j < kDifferenceMetrics; ++j) EXPECT_EQ(v[j], 0.0) << j;
}

// Chatter metrics on a known command sequence at the flight's update rule (every 10 integrator
// steps of 1 ms at 100 Hz): the command alternates by +-5 rad/s on every rotor at every update, so
// its RMS change is exactly 5; a motor touches a voltage limit in 2 of the 10 periods.
TEST(Metrics, CommandChatterAndSaturatedUpdatesCountControlPeriods) {
  FlightConfig cfg;  // dt 1 ms, 100 Hz: ratio 10
  const double h = cfg.integrator.dt;
  const Synthetic s{h, 100, [h](double t, StepSample& x) {
                      const long step = std::lround(t / h) - 1;  // the step this sample ends
                      const long update = step < 0 ? 0 : step / 10;
                      const double w = 200.0 + 5.0 * static_cast<double>(update % 2);
                      x.rotor_speed_cmd = {w, w, w, w};
                      x.voltage_saturated = (step == 14 || step == 47) ? 1 : 0;  // periods 1, 4
                    }};
  MetricsAccumulator m(cfg, nullptr);
  fly_synthetic(s, {&m});
  const auto v = m.finish(ok_outcome(0.1), Status::ok);
  EXPECT_NEAR(v[command_chatter], 5.0, quadmc::test::tol(tol::kRoundOff));
  EXPECT_EQ(v[saturated_update_fraction], 0.2);
  EXPECT_EQ(metric_specs()[command_chatter].units, "rad/s");
}

// e = integral of (k t)^2 = k^2 T^3 / 3; the trapezoid rule's error is k^2 T h^2 / 6 exactly
// (second derivative constant), so halving h divides it by 4.
TEST(Metrics, DifferenceIntegralIsTrapezoidWithSecondOrderError) {
  FlightConfig cfg;
  const double k = 3.0, T = 2.0;
  auto error_for = [&](int n) {
    const double h = T / n;
    ReferenceTrack track;
    ReferenceRecorder rec(track);
    MetricsAccumulator mref(cfg, nullptr);
    fly_synthetic({h, n,
                   [](double t, StepSample& x) {
                     x.rotor_speed = {t, 2 * t, 0, 0};
                   }},
                  {&rec, &mref});
    MetricsAccumulator mvar(cfg, &track);
    fly_synthetic({h, n,
                   [&](double t, StepSample& x) {
                     x.rotor_speed = {t + k * t, 2 * t, 0, 5.0};
                     x.position = {0.5, 0, 0};
                     x.euler = {0.1, -0.2, std::numbers::pi - 0.05};
                   }},
                  {&mvar});
    const auto v = mvar.finish(ok_outcome(T), Status::ok);
    const double tol_abs = quadmc::test::tol(tol::kRoundOff) * 100;
    EXPECT_NEAR(v[e_rotor2], 0.0, tol_abs);
    EXPECT_NEAR(v[e_rotor4], 25.0 * T, tol_abs);
    EXPECT_NEAR(v[int_sq_position_dev], 0.25 * T, tol_abs);
    EXPECT_NEAR(v[int_sq_roll_dev], 0.01 * T, tol_abs);
    EXPECT_NEAR(v[int_sq_pitch_dev], 0.04 * T, tol_abs);
    EXPECT_NEAR(v[int_sq_yaw_dev], std::pow(std::numbers::pi - 0.05, 2) * T, tol_abs);
    const double exact = k * k * T * T * T / 3.0;
    EXPECT_NEAR(v[e_rotor1] - exact, k * k * T * h * h / 6.0, tol_abs);
    return v[e_rotor1] - exact;
  };
  const double e1 = error_for(100), e2 = error_for(200);
  EXPECT_NEAR(e1 / e2, 4.0, quadmc::test::tol(tol::kTrapezoidErrorRatio));
}

TEST(Metrics, YawDifferenceIsWrapped) {
  const double t = quadmc::test::tol(tol::kWrapAngle);
  EXPECT_NEAR(wrap_angle(2 * std::numbers::pi - 0.1), -0.1, t);
  EXPECT_NEAR(wrap_angle(-2 * std::numbers::pi + 0.1), 0.1, t);
  EXPECT_NEAR(wrap_angle(0.3), 0.3, 0.0);
}

// The in-range shortcut returns what std::remainder returns, bit for bit (signed zeros, +-pi,
// the doubles next to pi, NaN, and angles of many turns).
TEST(Metrics, WrapAngleIsRemainderBitForBit) {
  const double pi = std::numbers::pi;
  std::vector<double> a = {0.0,
                           -0.0,
                           pi,
                           -pi,
                           std::nextafter(pi, 0.0),
                           std::nextafter(pi, 4.0),
                           -std::nextafter(pi, 0.0),
                           -std::nextafter(pi, 4.0),
                           2 * pi,
                           -2 * pi,
                           3 * pi,
                           1e-300,
                           1e300,
                           std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()};
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  for (int i = 0; i < 100000; ++i) a.push_back(u(gen));
  for (double v : a) {
    const double want = std::remainder(v, 2.0 * pi), got = wrap_angle(v);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want)) << v;
  }
}

TEST(Metrics, PhasesSplitAtTheManoeuvreStart) {
  FlightConfig cfg;
  cfg.scenario.hover_altitude = 1.0;
  Synthetic s{0.01, 1000,
              [](double t, StepSample& x) {
                // Hover signals constant up to and including t = 5 (no interval straddles a
                // jump); the velocity error is 2 everywhere.
                const bool after = t > 5.0;
                x.position = {after ? 5.0 : 0.0, after ? 4.0 : 1.5, after ? 4.0 : 0.0};
                x.desired_velocity = {1.0, 0.0, 0.0};
                x.velocity_inertial = {1.0, 2.0, 0.0};
                x.euler = {std::numbers::pi / 4, std::numbers::pi / 4, 1.5 * std::numbers::pi};
              },
              5.0};
  MetricsAccumulator m(cfg, nullptr);
  fly_synthetic(s, {&m});
  const auto v = m.finish(ok_outcome(10.0), Status::ok);
  const double t = quadmc::test::tol(tol::kRoundOff);
  EXPECT_NEAR(v[rms_velocity_error], 2.0, t);  // |vd - v| = 2 throughout the manoeuvre
  EXPECT_NEAR(v[rms_altitude_error_hover], 0.5, t);
  // Desired position at the end: (0, 1, 0) + 5 s * (1, 0, 0); actual (5, 4, 4): error 5.
  const double deg = quadmc::test::tol(tol::kMetricInDegrees);
  EXPECT_NEAR(v[final_position_error], 5.0, 5.0 * t);
  EXPECT_NEAR(v[max_tilt_deg], 60.0, deg);  // acos(cos45 cos45)
  EXPECT_NEAR(v[yaw_drift_deg], -90.0, deg);
}

TEST(Metrics, FailuresMakeDifferencesNaNAndRecordTheTime) {
  FlightConfig cfg;
  ReferenceTrack track;
  ReferenceRecorder rec(track);
  MetricsAccumulator mref(cfg, nullptr);
  auto fill = [](double t, StepSample& x) { x.rotor_speed = {t, t, t, t}; };
  fly_synthetic({0.01, 100, fill}, {&rec, &mref});
  // Reference failed: its own and every variant's difference metrics are NaN.
  const Outcome failed{Status::diverged, 0.7, 70, "diverged"};
  const auto vr = mref.finish(failed, Status::diverged);
  EXPECT_TRUE(std::isnan(vr[e_rotor1]));
  EXPECT_EQ(vr[failure_time], 0.7);
  MetricsAccumulator mvar(cfg, &track);
  fly_synthetic({0.01, 100, fill}, {&mvar});
  const auto vv = mvar.finish(ok_outcome(1.0), Status::diverged);
  for (std::size_t j = 0; j < kDifferenceMetrics; ++j) EXPECT_TRUE(std::isnan(vv[j])) << j;
  EXPECT_FALSE(std::isnan(vv[int_rotor_speed_sq]));
  // A variant that failed itself, after fewer steps than the reference: NaN, no error.
  MetricsAccumulator mshort(cfg, &track);
  fly_synthetic({0.01, 40, fill}, {&mshort});
  const auto vs = mshort.finish(Outcome{Status::crashed, 0.4, 40, "crashed"}, Status::ok);
  EXPECT_TRUE(std::isnan(vs[e_rotor3]));
  EXPECT_EQ(vs[failure_time], 0.4);
}

// The metric windows (FlightConfig::metrics, docs/metrics.md "Windows") on known trajectories.
MetricWindows legacy_windows() {
  MetricWindows w;
  w.window_start = w.hover_window_start = w.maneuver_skip = 0.0;
  return w;
}

// A velocity error of 3 m/s for the first second of the manoeuvre (a step transient), 0.5 after:
// the 1 s skip leaves exactly 0.5; the whole phase mixes both.
TEST(MetricWindows, TheManoeuvreWindowExcludesTheStep) {
  FlightConfig cfg;
  cfg.scenario.maneuver_start = 5.0;
  cfg.metrics.maneuver_skip = 1.0;
  const double h = 0.01;
  const Synthetic s{h, 1000,
                    [](double t, StepSample& x) {
                      const bool maneuvering = t >= 5.0;
                      const double e = !maneuvering ? 0.0 : (t < 6.0 - 0.005 ? 3.0 : 0.5);
                      x.desired_velocity = {maneuvering ? 1.0 : 0.0, 0.0, 0.0};
                      x.velocity_inertial = {x.desired_velocity.x() - e, 0.0, 0.0};
                    },
                    5.0};
  MetricsAccumulator skipped(cfg, nullptr);
  FlightConfig whole_cfg = cfg;
  whole_cfg.metrics = legacy_windows();
  MetricsAccumulator whole(whole_cfg, nullptr);
  fly_synthetic(s, {&skipped, &whole});
  const double t = quadmc::test::tol(tol::kRoundOff);
  EXPECT_NEAR(skipped.finish(ok_outcome(10.0), Status::ok)[rms_velocity_error], 0.5, t);
  // Whole phase [5, 10]: 99 intervals at 9, the one ending at 6 at (9 + 0.25)/2, 400 at 0.25.
  const double mean_sq = (99 * h * 9.0 + h * (9.0 + 0.25) / 2 + 400 * h * 0.25) / 5.0;
  EXPECT_NEAR(whole.finish(ok_outcome(10.0), Status::ok)[rms_velocity_error], std::sqrt(mean_sq),
              t);
  // A skip past the end of the flight: an empty window, NaN (validate warns).
  cfg.metrics.maneuver_skip = 6.0;
  MetricsAccumulator empty(cfg, nullptr);
  fly_synthetic(s, {&empty});
  EXPECT_TRUE(std::isnan(empty.finish(ok_outcome(10.0), Status::ok)[rms_velocity_error]));
}

// A decaying step e(t) = exp(-3 (t - 5)) after the manoeuvre start (the closed loop's slowest
// mode): the rms over [5 + skip, T] is sqrt((exp(-6 skip) - exp(-6 (T - 5))) / (6 (T - 5 - skip))).
TEST(MetricWindows, TheWindowedRmsOfADecayingStepIsKnown) {
  const double T = 10.0, h = 1e-3;
  for (const double skip : {0.0, 0.5, 2.0}) {
    FlightConfig cfg;
    cfg.metrics.maneuver_skip = skip;
    MetricsAccumulator m(cfg, nullptr);
    fly_synthetic(
        {h, 10000,
         [](double t, StepSample& x) {
           x.desired_velocity = {t >= 5.0 ? 1.0 : 0.0, 0.0, 0.0};
           x.velocity_inertial = {t >= 5.0 ? 1.0 - std::exp(-3.0 * (t - 5.0)) : 0.0, 0.0, 0.0};
         },
         5.0},
        {&m});
    const double exact =
        std::sqrt((std::exp(-6.0 * skip) - std::exp(-6.0 * (T - 5.0))) / (6.0 * (T - 5.0 - skip)));
    EXPECT_NEAR(m.finish(ok_outcome(T), Status::ok)[rms_velocity_error], exact,
                quadmc::test::tol(tol::kTrapezoidDecay) * exact)
        << "skip " << skip;
  }
}

// Take-off: on the ground (y = 0) until 2 s, then at 1 m with a horizontal offset of (0.3, 0.4):
// the hover window from 3 s sees only the steady hover, 0 altitude and 0.5 m position error.
TEST(MetricWindows, TheHoverWindowExcludesTakeOff) {
  FlightConfig cfg;  // hover_altitude 1, maneuver_start 5, hover_window_start 3
  const double h = 0.01;
  const Synthetic s{h, 700,
                    [](double t, StepSample& x) {
                      const bool up = t >= 2.0 - 0.005;
                      x.position = up ? Eigen::Vector3d(0.3, 1.0, 0.4) : Eigen::Vector3d::Zero();
                    },
                    5.0};
  MetricsAccumulator steady(cfg, nullptr);
  FlightConfig with_cfg = cfg;
  with_cfg.metrics = legacy_windows();
  MetricsAccumulator with_takeoff(with_cfg, nullptr);
  fly_synthetic(s, {&steady, &with_takeoff});
  const double t = quadmc::test::tol(tol::kRoundOff);
  const auto v = steady.finish(ok_outcome(7.0), Status::ok);
  EXPECT_NEAR(v[rms_altitude_error_hover], 0.0, t);
  EXPECT_NEAR(v[rms_position_error_hover], 0.5, t);
  // Hover phase [0, 5): 199 intervals on the ground (error^2 1), one (1 + 0.25)/2 or (1 + 0)/2,
  // 300 in the air (0.25 or 0).
  const auto w = with_takeoff.finish(ok_outcome(7.0), Status::ok);
  EXPECT_NEAR(w[rms_altitude_error_hover], std::sqrt((199 * h + h / 2) / 5.0), t);
  EXPECT_NEAR(w[rms_position_error_hover],
              std::sqrt((199 * h + h * 1.25 / 2 + 300 * h * 0.25) / 5.0), t);
}

// window_start 0.5 s of a 2 s flight: integrals, time means, the largest tilt and the per-update
// metrics see only [0.5, 2]; the final-state metrics do not depend on the window.
TEST(MetricWindows, TheWindowStartAppliesToEveryAccumulatedMetric) {
  FlightConfig cfg;  // dt 1 ms, 100 Hz: an update every 10 steps
  cfg.metrics = legacy_windows();
  cfg.metrics.window_start = 0.5;
  FlightConfig whole_cfg = cfg;
  whole_cfg.metrics.window_start = 0.0;
  const double h = cfg.integrator.dt;
  ReferenceTrack track;
  ReferenceRecorder rec(track);
  fly_synthetic({h, 2000, [](double, StepSample&) {}}, {&rec});
  MetricsAccumulator windowed(cfg, &track), whole(whole_cfg, &track);
  fly_synthetic({h, 2000,
                 [h](double t, StepSample& x) {
                   x.rotor_speed = {2.0, 0.0, 0.0, 0.0};
                   const bool early = t < 0.45;
                   x.euler = early ? Eigen::Vector3d(std::numbers::pi / 4, std::numbers::pi / 4, 0)
                                   : Eigen::Vector3d::Zero();
                   x.voltage_saturated = early ? 4 : 0;
                   const long update = std::max(0L, std::lround(t / h) - 1) / 10;
                   const double c = 200.0 + (early ? 50.0 * static_cast<double>(update % 2) : 0.0);
                   x.rotor_speed_cmd = {c, c, c, c};
                   x.position = {0.0, 1.0, 3.0};
                 }},
                {&windowed, &whole});
  const auto v = windowed.finish(ok_outcome(2.0), Status::ok);
  const auto w = whole.finish(ok_outcome(2.0), Status::ok);
  const double t = quadmc::test::tol(tol::kRoundOff);
  EXPECT_NEAR(v[e_rotor1], 4.0 * 1.5, 100 * t);  // (0 - 2)^2 over 1.5 s
  EXPECT_NEAR(w[e_rotor1], 4.0 * 2.0, 100 * t);
  EXPECT_NEAR(v[int_rotor_speed_sq], 4.0 * 1.5, 100 * t);
  EXPECT_EQ(v[max_tilt_deg], 0.0);
  EXPECT_NEAR(w[max_tilt_deg], 60.0, quadmc::test::tol(tol::kMetricInDegrees));
  EXPECT_EQ(v[saturation_fraction], 0.0);
  EXPECT_GT(w[saturation_fraction], 0.2);
  EXPECT_EQ(v[command_chatter], 0.0);
  EXPECT_EQ(v[saturated_update_fraction], 0.0);
  EXPECT_GT(w[command_chatter], 10.0);
  EXPECT_EQ(v[final_position_error], w[final_position_error]);
  EXPECT_EQ(v[yaw_drift_deg], w[yaw_drift_deg]);
  // A window past the flight: no sample, the largest tilt is NaN.
  cfg.metrics.window_start = 5.0;
  MetricsAccumulator none(cfg, nullptr);
  fly_synthetic({h, 2000, [](double, StepSample&) {}}, {&none});
  EXPECT_TRUE(std::isnan(none.finish(ok_outcome(2.0), Status::ok)[max_tilt_deg]));
}

// The paper's scenario flown for real (simplified model, calm): the metric windows change what
// is measured, not the flight, so one flight feeds both accumulators. With the whole phases
// (numerics version 2 definitions) the take-off dominates the hover metrics and the step at
// maneuver_start (|v_desired(5)| = sqrt(1.25) m/s) dominates rms_velocity_error; the default
// windows measure the steady hover and the tracking.
TEST(MetricWindows, DefaultWindowsMeasureTheSteadyPhasesOfThePapersFlight) {
  const FlightConfig cfg;
  FlightConfig legacy_cfg = cfg;
  legacy_cfg.metrics = legacy_windows();
  MetricsAccumulator steady(cfg, nullptr), legacy(legacy_cfg, nullptr);
  flight::Observer* obs[] = {&steady, &legacy};
  const auto out = flight::fly(cfg, Factors{}, nullptr, obs);
  ASSERT_EQ(out.status, Status::ok) << out.message;
  const auto v = steady.finish(out, Status::ok);
  const auto w = legacy.finish(out, Status::ok);
  // Whole-flight metrics are the same arithmetic with window_start 0: bit for bit.
  for (const auto m : {e_rotor1, int_rotor_speed_sq, energy_J, saturation_fraction, max_tilt_deg,
                       command_chatter, final_position_error})
    EXPECT_EQ(v[m], w[m]) << metric_specs()[m].name;
  EXPECT_GT(w[rms_altitude_error_hover], 0.25);                   // the climb from 0 to 1 m: 0.294
  EXPECT_LT(v[rms_altitude_error_hover], tol::kSteadyHoverRms);   // steady hover
  EXPECT_LT(v[rms_position_error_hover], tol::kSteadyHoverRms);   // calm: no drift
  EXPECT_GT(w[rms_velocity_error], 3.0 * v[rms_velocity_error]);  // the step: 0.174 vs 0.023
}

}  // namespace
}  // namespace quadmc::runner
