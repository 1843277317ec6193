// A flight that never leaves the ground is not "ok": the controller asks for lift, but a vehicle
// far too heavy for its rotors (or a supply far too weak) stays at rest on the ground for the
// whole scenario, and the outcome says so.
#include <gtest/gtest.h>

#include <algorithm>

#include "quadmc/flight/flight.hpp"
#include "recorder.hpp"

namespace quadmc::flight {
namespace {

// Flies cfg with every factor on and checks what a grounded flight is: the whole scenario flown,
// the vehicle at rest where it started at every step, and a message giving the time.
testing::Recorder fly_grounded(const FlightConfig& cfg) {
  testing::Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_EQ(o.status, Status::grounded) << o.message;
  EXPECT_EQ(o.message, "never left the ground in " + std::to_string(o.end_time) +
                           " s (thrust never exceeded the weight)");
  EXPECT_NEAR(o.end_time, cfg.scenario.duration, cfg.integrator.dt / 2);
  EXPECT_EQ(static_cast<std::size_t>(o.steps), rec.samples.size());
  EXPECT_EQ(rec.finishes, 1);
  EXPECT_EQ(rec.outcome.status, Status::grounded);
  for (const auto& s : rec.samples) {
    EXPECT_EQ(s.position, rec.initial.position) << "t = " << s.t;
    EXPECT_EQ(s.velocity_inertial, Eigen::Vector3d::Zero()) << "t = " << s.t;
    EXPECT_EQ(s.euler, rec.initial.euler) << "t = " << s.t;
  }
  return rec;
}

TEST(Grounded, AVehicleTooHeavyToLiftOffIsGroundedWithItsRotorsAtTheirLimit) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  cfg.vehicle.mass = 1e6;  // kg: weight far beyond the rotors' thrust
  const auto rec = fly_grounded(cfg);
  ASSERT_FALSE(rec.samples.empty());
  // The altitude loop asks for all the lift there is: every command at the speed limit.
  for (const double w : rec.samples.back().w_cmd) EXPECT_EQ(w, cfg.controller.max_rotor_speed);
  EXPECT_STREQ(kStatusNames[static_cast<int>(Status::grounded)], "grounded");
}

TEST(Grounded, AFeebleSupplyIsGroundedWithItsRotorsBarelyTurning) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  cfg.motor.voltage_max = 1e-3;  // V
  const auto rec = fly_grounded(cfg);
  ASSERT_FALSE(rec.samples.empty());
  // At 1 mV the motors turn at most U / k_e (no load): far below the hover speed.
  const double no_load = cfg.motor.voltage_max / cfg.motor.back_emf;
  for (const double w : rec.samples.back().w) EXPECT_LE(w, no_load);
  for (const double v : rec.samples.back().voltage) EXPECT_LE(v, cfg.motor.voltage_max);
}

TEST(Grounded, ANormalFlightLeavesTheGroundAndIsOk) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  testing::Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_EQ(o.status, Status::ok) << o.message;
  EXPECT_EQ(o.message, "");
  double top = 0;
  for (const auto& s : rec.samples) top = std::max(top, s.position[1]);
  EXPECT_GT(top, 0.5 * cfg.scenario.hover_altitude);  // y is up
}

}  // namespace
}  // namespace quadmc::flight
