// Ground contact: at rest while thrust < weight (no penetration, no bounce), lift-off, and a
// touchdown after lift-off is a crash.
#include "quadmc/flight/ground.hpp"

#include <gtest/gtest.h>

#include "quadmc/control/linearisation.hpp"
#include "recorder.hpp"

namespace quadmc::flight {
namespace {

namespace idx = model::idx;
using testing::Recorder;

// The flight loop's use of the two parts: the contact at the step's altitude, then the hold.
Contact contact_after_step(GroundState& g, model::StateVector& x) {
  const Contact c = ground_contact(g, x[idx::position + 1]);
  if (c == Contact::on_ground) hold_on_ground(g, x);
  return c;
}

TEST(Ground, HeldAtRestWhileTheStepWouldSinkIt) {
  GroundState g;
  model::StateVector x = model::initial_state();
  x[idx::position + 1] = -1e-6;  // the step sank it
  x[idx::velocity + 1] = -1e-3;
  x[idx::position] = 1e-7;   // and a side force pushed it
  x[idx::omega + 2] = 0.01;  // and a torque turned it
  x[idx::rotor_speed + 2] = 123.0;
  EXPECT_EQ(contact_after_step(g, x), Contact::on_ground);
  model::StateVector expect = model::initial_state();
  expect[idx::rotor_speed + 2] = 123.0;  // the rotors keep spinning up
  EXPECT_EQ(x, expect);
  EXPECT_TRUE(g.on_ground);
}

TEST(Ground, LiftOffThenTouchdown) {
  GroundState g;
  model::StateVector x = model::initial_state();
  x[idx::position + 1] = 1e-9;
  EXPECT_EQ(contact_after_step(g, x), Contact::lifted_off);
  EXPECT_EQ(x[idx::position + 1], 1e-9);
  EXPECT_FALSE(g.on_ground);
  x[idx::position + 1] = 0.5;
  EXPECT_EQ(contact_after_step(g, x), Contact::airborne);
  x[idx::position + 1] = 0.0;
  EXPECT_EQ(contact_after_step(g, x), Contact::touched_down);
}

// Rotor speeds limited below the hover speed: thrust < weight for the whole flight; the vehicle
// must stay exactly at rest on the ground at every step, never below it and never moving.
TEST(Ground, ThrustBelowWeightStaysAtRestInClosedLoop) {
  FlightConfig cfg;
  cfg.scenario.duration = 8.0;  // through the manoeuvre start at 5 s
  cfg.controller.max_rotor_speed = 0.95 * control::linearise_hover(cfg.vehicle).hover_speed;
  Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_EQ(o.status, Status::grounded) << o.message;  // never lifted off: not "ok"
  ASSERT_EQ(rec.samples.size(), 8000u);
  for (const auto& s : rec.samples) {
    ASSERT_EQ(s.position, Eigen::Vector3d::Zero()) << "t = " << s.t;
    ASSERT_EQ(s.velocity_body, Eigen::Vector3d::Zero()) << "t = " << s.t;
    ASSERT_EQ(s.omega, Eigen::Vector3d::Zero()) << "t = " << s.t;
    ASSERT_EQ(s.euler, Eigen::Vector3d::Zero()) << "t = " << s.t;
  }
  // The rotors did spin up to (nearly) their limit meanwhile.
  EXPECT_GT(rec.samples.back().w[0], 0.9 * cfg.controller.max_rotor_speed);
}

// Take-off in the paper scenario: at rest until thrust exceeds weight, then airborne for good.
TEST(Ground, TakeOffIsMonotonic) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::full(), rec);
  ASSERT_EQ(o.status, Status::ok) << o.message;
  std::size_t lift = 0;
  while (lift < rec.samples.size() && rec.samples[lift].position.y() == 0.0) ++lift;
  ASSERT_GT(lift, 2u);  // the motors need time to spin up past the hover speed
  ASSERT_LT(lift, rec.samples.size());
  const Vehicle v;
  auto thrust = [&](const testing::Recorded& s) {
    double sum = 0.0;
    for (double w : s.w) sum += v.thrust_coeff * w * w;
    return sum;
  };
  // The last held step started below the weight; the lift-off step ended above it.
  EXPECT_LT(thrust(rec.samples[lift - 2]), v.mass * v.gravity);
  EXPECT_GT(thrust(rec.samples[lift]), v.mass * v.gravity);
  for (std::size_t i = lift; i < rec.samples.size(); ++i) {
    ASSERT_GT(rec.samples[i].position.y(), 0.0) << "t = " << rec.samples[i].t;
  }
}

TEST(Ground, TouchingDownAfterLiftOffIsACrash) {
  FlightConfig cfg;
  cfg.scenario.maneuver_start = 4.0;
  cfg.scenario.velocity = {AxisCommand{}, AxisCommand{-1.0, {}}, AxisCommand{}};  // descend
  Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::simplified(), rec);
  EXPECT_EQ(o.status, Status::crashed) << o.message;
  EXPECT_GT(o.end_time, 4.5);  // ~1 m at ~1 m/s
  EXPECT_LT(o.end_time, 6.0);
  EXPECT_FALSE(o.message.empty());
  EXPECT_LE(rec.samples.back().position.y(), 0.0);
  EXPECT_EQ(rec.samples.back().t, o.end_time);
}

}  // namespace
}  // namespace quadmc::flight
