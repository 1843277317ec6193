// The paper's scenario as a reference signal (MODEL.md section 7).
#include "quadmc/flight/scenario.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "support/tolerance.hpp"

namespace quadmc::flight {
namespace {

using test::tol;
namespace tl = test::tolerance;

TEST(Scenario, PaperDesiredVelocity) {
  const Scenario s;
  EXPECT_EQ(desired_velocity(s, 0.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(desired_velocity(s, 4.999), Eigen::Vector3d::Zero());
  for (double t : {5.0, 7.3, 12.0, 25.0}) {
    const Eigen::Vector3d v = desired_velocity(s, t);
    EXPECT_NEAR(v.x(), std::sin(t), tol(tl::kRoundOff));
    EXPECT_NEAR(v.y(), 0.5, tol(tl::kRoundOff));
    EXPECT_NEAR(v.z(), std::sin(t + std::numbers::pi / 2), tol(tl::kRoundOff));
  }
}

TEST(Scenario, SumOfSinusoidsPerAxis) {
  Scenario s;
  s.maneuver_start = 1.0;
  s.velocity[0] = {0.2, {{1.0, 2.0, 0.1}, {0.5, 3.0, -1.0}}};
  s.velocity[1] = {-0.1, {}};
  s.velocity[2] = {0.0, {}};
  const double t = 1.7;
  const Eigen::Vector3d v = desired_velocity(s, t);
  EXPECT_NEAR(v.x(), 0.2 + std::sin(2.0 * t + 0.1) + 0.5 * std::sin(3.0 * t - 1.0),
              tol(tl::kRoundOff));
  EXPECT_NEAR(v.y(), -0.1, tol(tl::kRoundOff));
  EXPECT_EQ(v.z(), 0.0);
}

TEST(Scenario, ReferenceSwitchesFromHoverToManoeuvre) {
  Scenario s;
  s.hover_altitude = 2.5;
  s.desired_yaw = 0.3;
  const control::Reference h = reference(s, 1.0);
  EXPECT_TRUE(h.hold_altitude);
  EXPECT_EQ(h.altitude, 2.5);
  EXPECT_EQ(h.velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(h.yaw, 0.3);
  const control::Reference m = reference(s, 5.0);
  EXPECT_FALSE(m.hold_altitude);
  EXPECT_NE(m.segment, h.segment);
  EXPECT_EQ(m.velocity, desired_velocity(s, 5.0));
}

}  // namespace
}  // namespace quadmc::flight
