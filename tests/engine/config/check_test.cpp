// config::check (check.cpp): the physical validity of a FlightConfig at the edges of each range
// (json_test.cpp reads the same issues from JSON).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "quadmc/config/json.hpp"

namespace quadmc::config {
namespace {

std::vector<Issue> issues_of(const FlightConfig& cfg) {
  std::vector<Issue> issues;
  check(cfg, issues, "/base");
  return issues;
}

// The one issue at `pointer`, or a failure naming every issue.
std::string only_issue(const FlightConfig& cfg, const std::string& pointer) {
  const auto issues = issues_of(cfg);
  if (issues.size() != 1 || issues[0].pointer != pointer) {
    ADD_FAILURE() << "expected one issue at " << pointer << ", got:\n" << format_issues(issues);
    return "";
  }
  return issues[0].message;
}

TEST(ConfigCheck, TheDefaultsAreValid) {
  EXPECT_TRUE(issues_of(FlightConfig{}).empty()) << format_issues(issues_of(FlightConfig{}));
}

TEST(ConfigCheck, PositiveMeansAboveZeroAndFinite) {
  for (const double bad : {0.0, -0.0, -1e-300, std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()}) {
    FlightConfig c;
    c.vehicle.mass = bad;
    EXPECT_NE(only_issue(c, "/base/vehicle/mass").find("expected a finite number > 0"),
              std::string::npos)
        << bad;
  }
  FlightConfig tiny;
  tiny.vehicle.thrust_coeff = 1e-300;
  EXPECT_TRUE(issues_of(tiny).empty());
}

TEST(ConfigCheck, NonNegativeAcceptsZeroButNotBelowOrNaN) {
  FlightConfig zero;
  zero.vehicle.rotor_inertia = 0.0;
  zero.wind.initial_speed = 0.0;
  EXPECT_TRUE(issues_of(zero).empty()) << format_issues(issues_of(zero));
  for (const double bad : {-1e-300, std::numeric_limits<double>::quiet_NaN()}) {
    FlightConfig c;
    c.vehicle.rotor_inertia = bad;
    EXPECT_NE(only_issue(c, "/base/vehicle/rotor_inertia").find(">= 0"), std::string::npos) << bad;
  }
}

TEST(ConfigCheck, FillFractionsLieInZeroToOne) {
  for (const double ok : {0.0, 0.5, 1.0}) {
    FlightConfig c;
    c.vehicle.fill_lateral = c.vehicle.fill_base = ok;
    EXPECT_TRUE(issues_of(c).empty()) << ok;
  }
  for (const double bad : {-0.01, 1.01, 50.0, std::numeric_limits<double>::quiet_NaN()}) {
    FlightConfig c;
    c.vehicle.fill_base = bad;
    EXPECT_NE(only_issue(c, "/base/vehicle/fill_base").find("a fraction in [0, 1]"),
              std::string::npos)
        << bad;
  }
}

TEST(ConfigCheck, DerivedGainsNeedStrictlyNegativePoles) {
  FlightConfig c;
  c.controller.derive_gains = true;
  c.controller.vertical_pole = 0.0;  // a marginal loop
  EXPECT_NE(only_issue(c, "/base/controller/vertical_pole").find("finite negative"),
            std::string::npos);
  c.controller.vertical_pole = -1.0;
  c.controller.yaw_poles[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(only_issue(c, "/base/controller/yaw_poles/1").find("finite negative"),
            std::string::npos);
  // Given gains: the poles are not used, so not checked.
  c.controller.derive_gains = false;
  EXPECT_TRUE(issues_of(c).empty()) << format_issues(issues_of(c));
}

TEST(ConfigCheck, TheStepDividesTheControlPeriodAndIsNoLonger) {
  FlightConfig c;  // 100 Hz: a 10 ms period
  c.integrator.dt = 0.01;
  EXPECT_TRUE(issues_of(c).empty()) << "a step of exactly one period";
  c.integrator.dt = 0.0125;  // longer by a quarter: refused, not rounded to one step
  EXPECT_NE(only_issue(c, "/base/integrator/dt").find("no longer than the control period"),
            std::string::npos);
  c.integrator.dt = 0.004;  // 2.5 steps per period
  EXPECT_NE(only_issue(c, "/base/integrator/dt").find("integer multiple"), std::string::npos);
}

TEST(ConfigCheck, GustStepsComeInTimeOrderFromTheFirstPairOn) {
  FlightConfig c;
  ASSERT_GE(c.wind.gusts.size(), 2u);
  c.wind.gusts[1].start = c.wind.gusts[0].start;  // the same start: allowed
  EXPECT_TRUE(issues_of(c).empty()) << format_issues(issues_of(c));
  c.wind.gusts[1].start = std::nextafter(c.wind.gusts[0].start, -1.0);
  EXPECT_NE(only_issue(c, "/base/wind/gusts/1/start").find("no earlier than the previous step's"),
            std::string::npos);
}

}  // namespace
}  // namespace quadmc::config
