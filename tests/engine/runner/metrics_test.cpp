#include "quadmc/runner/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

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
  EXPECT_NEAR(e1 / e2, 4.0, 1e-6);
}

TEST(Metrics, YawDifferenceIsWrapped) {
  EXPECT_NEAR(wrap_angle(2 * std::numbers::pi - 0.1), -0.1, 1e-15);
  EXPECT_NEAR(wrap_angle(-2 * std::numbers::pi + 0.1), 0.1, 1e-15);
  EXPECT_NEAR(wrap_angle(0.3), 0.3, 0.0);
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
  EXPECT_NEAR(v[final_position_error], 5.0, 1e-9);
  EXPECT_NEAR(v[max_tilt_deg], 60.0, 1e-9);  // acos(cos45 cos45)
  EXPECT_NEAR(v[yaw_drift_deg], -90.0, 1e-9);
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

}  // namespace
}  // namespace quadmc::runner
