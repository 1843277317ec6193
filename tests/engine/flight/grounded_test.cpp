// A flight that never leaves the ground is not "ok" (issue 15 item 10): the controller asks for
// lift, but a vehicle far too heavy for its rotors (or a supply far too weak) stays at rest.
#include <gtest/gtest.h>

#include "quadmc/flight/flight.hpp"
#include "recorder.hpp"

namespace quadmc::flight {
namespace {

TEST(Grounded, AVehicleTooHeavyToLiftOffIsGrounded) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  cfg.vehicle.mass = 1e6;  // kg: weight far beyond the rotors' thrust
  const Outcome o = fly(cfg, testing::full(), nullptr, {});
  EXPECT_EQ(o.status, Status::grounded) << o.message;
  EXPECT_NE(o.message.find("never left the ground"), std::string::npos) << o.message;
  EXPECT_STREQ(kStatusNames[static_cast<int>(Status::grounded)], "grounded");
}

TEST(Grounded, AFeebleSupplyIsGrounded) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  cfg.motor.voltage_max = 1e-3;  // V
  EXPECT_EQ(fly(cfg, testing::full(), nullptr, {}).status, Status::grounded);
}

TEST(Grounded, ANormalFlightIsNot) {
  FlightConfig cfg;
  cfg.scenario.duration = 2.0;
  EXPECT_EQ(fly(cfg, testing::full(), nullptr, {}).status, Status::ok);
}

}  // namespace
}  // namespace quadmc::flight
