// The flight loop's mechanics: observers, zero-order hold timing, errors as statuses, hover
// equilibrium in closed loop, turbulence draws shared by variants.
#include "quadmc/flight/flight.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "quadmc/control/linearisation.hpp"
#include "recorder.hpp"
#include "support/tolerance.hpp"

namespace quadmc::flight {
namespace {

using test::tol;
namespace tl = test::tolerance;
using testing::Recorder;

TEST(Flight, ObserverSeesEveryStepInOrder) {
  FlightConfig cfg;
  cfg.scenario.duration = 6.0;
  Recorder a, b;
  Observer* obs[] = {&a, &b};
  const Outcome o = fly(cfg, testing::full(), nullptr, obs);
  ASSERT_EQ(o.status, Status::ok) << o.message;
  EXPECT_EQ(o.steps, 6000);
  EXPECT_EQ(o.end_time, 6.0);
  EXPECT_TRUE(o.message.empty());
  for (const Recorder* r : {&a, &b}) {
    EXPECT_EQ(r->starts, 1);
    EXPECT_EQ(r->finishes, 1);
    EXPECT_EQ(r->outcome.steps, o.steps);
    EXPECT_EQ(r->initial.t, 0.0);
    ASSERT_EQ(static_cast<long>(r->samples.size()), o.steps);
    for (std::size_t n = 0; n < r->samples.size(); ++n) {
      ASSERT_EQ(r->samples[n].t, static_cast<double>(n + 1) * cfg.integrator.dt);
    }
  }
  // Every field is filled: during the manoeuvre with the full model none of them is zero.
  const auto& s = a.samples[5500];
  EXPECT_TRUE(s.maneuvering);
  EXPECT_GT(s.position.norm(), 0.0);
  EXPECT_GT(s.velocity_body.norm(), 0.0);
  EXPECT_GT(s.euler.norm(), 0.0);
  EXPECT_GT(s.omega.norm(), 0.0);
  EXPECT_GT(s.wind.norm(), 0.0);
  EXPECT_GT(s.desired.norm(), 0.0);
  EXPECT_GT((s.velocity_inertial - s.velocity_body).norm(), 0.0);  // rotated, not copied
  for (int k = 0; k < kRotors; ++k) {
    EXPECT_GT(s.w[k], 0.0);
    EXPECT_GT(s.w_cmd[k], 0.0);
    EXPECT_GT(s.current[k], 0.0);
    EXPECT_GT(s.voltage[k], 0.0);
  }
  EXPECT_FALSE(a.samples[4000].maneuvering);
}

// The wind is evaluated for the sample only if some observer reads it; nothing else changes.
TEST(Flight, SampleWindOnlyWhenAnObserverReadsIt) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  Recorder without(false), with(true), alone(false);
  Observer* both[] = {&without, &with};
  ASSERT_EQ(fly(cfg, testing::full(), nullptr, both).status, Status::ok);
  Observer* one[] = {&alone};
  ASSERT_EQ(fly(cfg, testing::full(), nullptr, one).status, Status::ok);
  ASSERT_EQ(alone.samples.size(), with.samples.size());
  for (std::size_t n = 0; n < with.samples.size(); n += 97) {
    EXPECT_TRUE(with.samples[n].wind.allFinite());
    EXPECT_EQ(without.samples[n].wind, with.samples[n].wind);  // one sample, shared
    EXPECT_TRUE(alone.samples[n].wind.array().isNaN().all());
    EXPECT_EQ(alone.samples[n].state, with.samples[n].state);
    EXPECT_EQ(alone.samples[n].voltage, with.samples[n].voltage);
  }
  EXPECT_GT(with.samples.back().wind.norm(), 0.0);
}

// Commands change only at control updates: the update at t = n dt (n a multiple of the ratio)
// is held over steps n .. n + ratio - 1, i.e. the samples at t = (n+1) dt .. (n+ratio) dt.
TEST(Flight, CommandsAreHeldBetweenControlUpdates) {
  for (double rate : {100.0, 50.0, 250.0}) {
    FlightConfig cfg;
    cfg.scenario.duration = 7.0;
    cfg.controller.rate_hz = rate;
    const long ratio = control_ratio(cfg);
    EXPECT_EQ(ratio, std::lround(1.0 / (rate * cfg.integrator.dt)));
    Recorder rec;
    ASSERT_EQ(testing::fly_recorded(cfg, testing::full(), rec).status, Status::ok);
    long changes = 0;
    for (std::size_t n = 1; n < rec.samples.size(); ++n) {
      const bool changed = rec.samples[n].w_cmd != rec.samples[n - 1].w_cmd;
      if (n % ratio != 0) {
        ASSERT_FALSE(changed) << "rate " << rate << " step " << n;
      }
      changes += changed ? 1 : 0;
    }
    // ... and they do change at (almost) every update while manoeuvring.
    EXPECT_GT(changes, static_cast<long>(0.9 * 7.0 * rate) - 1) << rate;
  }
}

TEST(Flight, ConfigurationErrorsBecomeStatusError) {
  FlightConfig cfg;
  cfg.controller.rate_hz = 300.0;  // 3.33 steps per update
  Recorder rec;
  Outcome o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_EQ(o.status, Status::error);
  EXPECT_NE(o.message.find("rate_hz"), std::string::npos) << o.message;
  EXPECT_EQ(rec.finishes, 1);

  cfg = FlightConfig{};
  cfg.wind.turbulence.enabled = true;  // but no stream
  o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_EQ(o.status, Status::error);
  EXPECT_NE(o.message.find("turbulence"), std::string::npos) << o.message;

  cfg = FlightConfig{};
  cfg.controller.horizontal_poles[0] = 1.0;
  o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_EQ(o.status, Status::error);
  EXPECT_NE(o.message.find("horizontal_poles[0]"), std::string::npos) << o.message;
}

TEST(Flight, CallerCanStopTheFlight) {
  FlightConfig cfg;
  Limits lim;
  int calls = 0;
  lim.stop_ctx = &calls;
  lim.check_every = 500;
  lim.should_stop = [](void* ctx) { return ++*static_cast<int*>(ctx) >= 3; };
  Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::full(), rec, nullptr, lim);
  EXPECT_EQ(o.status, Status::timeout);
  EXPECT_EQ(o.steps, 1500);
  EXPECT_EQ(calls, 3);
}

// Hover only: after take-off the closed loop settles on the equilibrium of the model, y = y_d,
// V = 0, level, every rotor at w_h = sqrt(m g / 4 b) (bldc: the feedforward makes w = w_d).
TEST(Flight, HoverEquilibriumInClosedLoop) {
  for (MotorModel motor : {MotorModel::bldc, MotorModel::ideal}) {
    FlightConfig cfg;
    cfg.motor.model = motor;
    cfg.scenario.duration = 12.0;
    cfg.scenario.maneuver_start = 100.0;  // never
    Recorder rec;
    ASSERT_EQ(testing::fly_recorded(cfg, testing::no_friction(), rec).status, Status::ok);
    const double wh = control::linearise_hover(cfg.vehicle).hover_speed;
    for (std::size_t n = 10000; n < rec.samples.size(); ++n) {
      const auto& s = rec.samples[n];
      ASSERT_NEAR(s.position.y(), 1.0, tol(tl::kHoverEquilibrium)) << s.t;
      ASSERT_NEAR(s.velocity_inertial.norm(), 0.0, tol(tl::kHoverEquilibrium)) << s.t;
      ASSERT_NEAR(s.euler.norm(), 0.0, tol(tl::kHoverEquilibrium)) << s.t;
      for (int k = 0; k < kRotors; ++k) {
        ASSERT_NEAR(s.w[k], wh, tol(tl::kHoverEquilibrium) * wh) << s.t;
      }
    }
  }
}

// Common random numbers: turbulence draws the same normals per step whatever the factors, and
// with the wind factor on it changes the flight.
TEST(Flight, TurbulenceDrawsAreSharedByVariants) {
  FlightConfig cfg;
  cfg.scenario.duration = 8.0;
  cfg.wind.turbulence.enabled = true;
  random::Stream s_full(7, 3, random::Purpose::turbulence);
  random::Stream s_simple(7, 3, random::Purpose::turbulence);
  Recorder r_full, r_simple, r_calm;
  ASSERT_EQ(testing::fly_recorded(cfg, testing::full(), r_full, &s_full).status, Status::ok);
  ASSERT_EQ(testing::fly_recorded(cfg, testing::simplified(), r_simple, &s_simple).status,
            Status::ok);
  // Each flight draws from its own copy of the stream: the caller's is untouched, so every variant
  // flown with it draws the same normals.
  EXPECT_EQ(s_full.words_drawn(), 0u);
  EXPECT_EQ(s_simple.words_drawn(), 0u);
  cfg.wind.turbulence.enabled = false;
  ASSERT_EQ(testing::fly_recorded(cfg, testing::full(), r_calm).status, Status::ok);
  EXPECT_NE(r_full.samples.back().state, r_calm.samples.back().state);
  // The same seed replays bit for bit.
  cfg.wind.turbulence.enabled = true;
  Recorder r_again;
  ASSERT_EQ(testing::fly_recorded(cfg, testing::full(), r_again, &s_full).status, Status::ok);
  EXPECT_EQ(r_again.samples.back().state, r_full.samples.back().state);
}

}  // namespace
}  // namespace quadmc::flight

namespace quadmc::flight {
namespace {

// The loop with the reference integrator: RK4 at 1 ms and DOPRI5 at tight tolerance fly the same
// closed-loop trajectory (the controller samples both at the same instants).
TEST(Flight, Rk4AgreesWithDopri5InClosedLoop) {
  FlightConfig cfg;
  cfg.scenario.duration = 7.0;  // take-off, hover and two seconds of manoeuvre
  Recorder rk4, dp;
  ASSERT_EQ(testing::fly_recorded(cfg, testing::full(), rk4).status, Status::ok);
  cfg.integrator.kind = IntegratorKind::dopri5;
  ASSERT_EQ(testing::fly_recorded(cfg, testing::full(), dp).status, Status::ok);
  ASSERT_EQ(rk4.samples.size(), dp.samples.size());
  double dx = 0.0, dw = 0.0;
  for (std::size_t n = 0; n < rk4.samples.size(); ++n) {
    dx = std::max(dx, (rk4.samples[n].position - dp.samples[n].position).norm());
    for (int k = 0; k < kRotors; ++k) {
      dw = std::max(dw, std::abs(rk4.samples[n].w[k] - dp.samples[n].w[k]));
    }
  }
  std::printf("[ rk4/dopri5 ] max |dx| = %.3e m, max |dw| = %.3e rad/s\n", dx, dw);
  EXPECT_LT(dx, tol(tl::kRk4VsDopri5Position));
  EXPECT_LT(dw, tol(tl::kRk4VsDopri5RotorSpeed));
}

}  // namespace
}  // namespace quadmc::flight

namespace quadmc::flight {
namespace {

// Channel signs through the real dynamics (A1's derivative), not only MODEL.md's torque formulas:
// a positive desired velocity along x (z) tilts the vehicle to theta < 0 (gamma > 0) and
// accelerates it that way; a positive desired yaw turns it to positive psi.
TEST(Flight, EachChannelMovesTheVehicleTheCommandedWay) {
  for (int axis : {0, 2, 3}) {
    FlightConfig cfg;
    cfg.scenario.duration = 6.0;
    cfg.scenario.maneuver_start = 5.0;
    cfg.scenario.velocity = {AxisCommand{}, AxisCommand{}, AxisCommand{}};
    if (axis < 3) cfg.scenario.velocity[axis].constant = 0.5;
    Recorder rec;
    if (axis == 3) {
      cfg.scenario.desired_yaw = 0.2;
      cfg.scenario.duration = 2.5;  // the yaw hold acts from the start
    }
    ASSERT_EQ(testing::fly_recorded(cfg, testing::full(), rec).status, Status::ok);
    const auto& end = rec.samples.back();
    if (axis == 0) {
      EXPECT_GT(end.velocity_inertial.x(), 0.25);   // half the step after 1 s
      EXPECT_LT(rec.samples[5100].euler.y(), 0.0);  // pitched nose-down about Z
    } else if (axis == 2) {
      EXPECT_GT(end.velocity_inertial.z(), 0.25);
      EXPECT_GT(rec.samples[5100].euler.x(), 0.0);  // rolled about X
    } else {
      EXPECT_GT(end.euler.z(), 0.1);
      EXPECT_LT(end.euler.z(), 0.3);
    }
  }
}

}  // namespace
}  // namespace quadmc::flight
