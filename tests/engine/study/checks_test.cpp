// Configs that cannot fly are errors, configs that will fly badly and parameters that cannot
// change any flight are warnings (checks.hpp); every one names its study-file pointer.
#include "quadmc/study/checks.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "quadmc/config/presets.hpp"
#include "quadmc/model/motor.hpp"
#include "quadmc/study/study.hpp"
#include "support/tolerance.hpp"

namespace quadmc::study {
namespace {

using nlohmann::json;

std::vector<Issue> issues_of(const json& j) {
  try {
    (void)parse_study(j);
  } catch (const ValidationError& e) {
    return e.issues;
  }
  return {};
}

bool mentions(const std::vector<Issue>& issues, const std::string& pointer,
              const std::string& text = "") {
  for (const auto& i : issues)
    if (i.pointer == pointer && i.message.find(text) != std::string::npos) return true;
  return false;
}

// Hover needs m g = 4 b w^2; the paper's vehicle hovers at 213.5 rad/s and its bldc motors reach
// 290.4 rad/s at 12 V (the positive root of k_M (U - k_e w)/R = d w^2): hover is 54 % of the
// maximum thrust, no warning.
TEST(Flyable, ThePapersVehicleHoversWithMargin) {
  const FlightConfig cfg;
  const double hover = std::sqrt(9.81 / (4 * 53.81e-6));
  EXPECT_NEAR(hover_rotor_speed(cfg), hover, test::tol(test::tolerance::kRoundOff) * hover);
  EXPECT_EQ(max_rotor_speed(cfg), model::steady_state_speed(cfg.motor, cfg.vehicle, 12.0));
  std::vector<Issue> errors, warnings;
  check_flyable(cfg, errors, warnings);
  EXPECT_TRUE(errors.empty());
  EXPECT_TRUE(warnings.empty());
}

// The mass at which hover takes exactly the maximum thrust: 4 b w_max^2 / g. Just above it the
// vehicle cannot hover (error), at 90 % of it hover takes 90 % of the thrust (warning).
TEST(Flyable, TooHeavyOrTooLowAVoltageIsAnErrorAndAThinMarginAWarning) {
  FlightConfig cfg;
  const double w = max_rotor_speed(cfg);
  const double m_max = 4 * cfg.vehicle.thrust_coeff * w * w / cfg.vehicle.gravity;
  std::vector<Issue> errors, warnings;
  cfg.vehicle.mass = m_max * 1.001;
  check_flyable(cfg, errors, warnings, "/base");
  EXPECT_TRUE(mentions(errors, "/base/motor/voltage_max", "cannot hover")) << format_issues(errors);
  errors.clear();
  cfg.vehicle.mass = 0.9 * m_max;
  check_flyable(cfg, errors, warnings, "/base");
  EXPECT_TRUE(errors.empty()) << format_issues(errors);
  EXPECT_TRUE(mentions(warnings, "/base/motor/voltage_max", "hover takes 90 %"))
      << format_issues(warnings);
  // A 1 mV supply: the motors barely turn.
  EXPECT_TRUE(mentions(issues_of({{"name", "v"}, {"base", {{"motor", {{"voltage_max", 1e-3}}}}}}),
                       "/base/motor/voltage_max", "cannot hover"));
  // Ideal motors are limited by the controller's rotor speed limit only.
  EXPECT_TRUE(mentions(issues_of({{"name", "i"},
                                  {"base",
                                   {{"motor", {{"model", "ideal"}}},
                                    {"controller", {{"max_rotor_speed", 200.0}}}}}}),
                       "/base/vehicle/mass", "controller.max_rotor_speed"));
}

// A 10^6 kg vehicle, gravity 0, a positive pole, a negative hover altitude: rejected before
// running, each at its pointer, in one pass with the parameter-range errors.
TEST(Flyable, ConfigsThatCannotFlyAreRejectedAllAtOnce) {
  const auto is = issues_of(
      {{"name", "c"},
       {"base",
        {{"vehicle", {{"gravity", 0.0}}},
         {"controller", {{"horizontal_poles", {-3.0, 1.0, -5.0}}, {"yaw_poles", {0.0, -3.0}}}},
         {"scenario", {{"hover_altitude", -1.0}, {"maneuver_start", -2.0}}}}},
       {"parameters", {{{"pointer", "/vehicle/mass"}, {"grid", {1.0, 1e6}}}}}});
  EXPECT_TRUE(mentions(is, "/base/vehicle/gravity", "> 0")) << format_issues(is);
  EXPECT_TRUE(mentions(is, "/base/controller/horizontal_poles/1", "negative closed-loop pole"));
  EXPECT_TRUE(mentions(is, "/base/controller/yaw_poles/0", "negative closed-loop pole"));
  EXPECT_TRUE(mentions(is, "/base/scenario/hover_altitude", "> 0"));
  EXPECT_TRUE(mentions(is, "/base/scenario/maneuver_start", ">= 0"));
  EXPECT_EQ(is.size(), 5u) << format_issues(is);
  // With a sound base, the parameter's 10^6 kg value is the error.
  EXPECT_TRUE(
      mentions(issues_of({{"name", "c"},
                          {"parameters", {{{"pointer", "/vehicle/mass"}, {"grid", {1.0, 1e6}}}}}}),
               "/parameters/0/grid/1", "cannot hover"));
}

TEST(Flyable, AManoeuvreAfterTheEndAndANonRigidInertiaAreWarnings) {
  const Study s = parse_study({{"name", "w"},
                               {"base",
                                {{"scenario", {{"duration", 4.0}, {"maneuver_start", 5.0}}},
                                 {"vehicle", {{"inertia", {{"Izz", 0.2}}}}}}}});
  EXPECT_TRUE(mentions(s.warnings, "/base/scenario/maneuver_start", "only hover"));
  EXPECT_TRUE(mentions(s.warnings, "/base/vehicle/inertia/Izz", "rigid body"));
  // Each moment against the sum of the two others: 0.25 < 0.1 + 0.3 is a rigid body (twice
  // Ixx, 0.2, would not be the bound), 0.45 > 0.1 + 0.3 is not.
  const auto inertia_warnings = [](double Ixx, double Iyy, double Izz) {
    return parse_study(
               {{"name", "i"},
                {"base", {{"vehicle", {{"inertia", {{"Ixx", Ixx}, {"Iyy", Iyy}, {"Izz", Izz}}}}}}}})
        .warnings;
  };
  EXPECT_TRUE(inertia_warnings(0.1, 0.3, 0.25).empty())
      << format_issues(inertia_warnings(0.1, 0.3, 0.25));
  const auto w = inertia_warnings(0.1, 0.3, 0.45);
  ASSERT_EQ(w.size(), 1u) << format_issues(w);
  EXPECT_EQ(w[0].pointer, "/base/vehicle/inertia/Izz");
  EXPECT_NE(w[0].message.find("> Ixx + Iyy = 0.4"), std::string::npos) << w[0].message;
}

// Metric windows (docs/metrics.md, "Windows"): negative times are errors at their pointers, in
// the same pass as the other base errors; windows that hold no interval are warnings.
TEST(Flyable, MetricWindowsAreCheckedAtTheirPointers) {
  const auto is = issues_of(
      {{"name", "m"},
       {"base",
        {{"metrics",
          {{"window_start", -1.0}, {"hover_window_start", -0.5}, {"maneuver_skip", -2.0}}},
         {"scenario", {{"maneuver_start", -2.0}}}}}});
  EXPECT_TRUE(mentions(is, "/base/metrics/window_start", ">= 0")) << format_issues(is);
  EXPECT_TRUE(mentions(is, "/base/metrics/hover_window_start", ">= 0"));
  EXPECT_TRUE(mentions(is, "/base/metrics/maneuver_skip", ">= 0"));
  EXPECT_TRUE(mentions(is, "/base/scenario/maneuver_start", ">= 0"));
  EXPECT_EQ(is.size(), 4u) << format_issues(is);
  EXPECT_TRUE(
      mentions(issues_of({{"name", "m"}, {"base", {{"metrics", {{"maneuver_skip", "2"}}}}}}),
               "/base/metrics/maneuver_skip"));
  EXPECT_TRUE(mentions(issues_of({{"name", "m"}, {"base", {{"metrics", {{"skip", 2.0}}}}}}),
                       "/base/metrics/skip"));
  // Defaults: both windows hold intervals of the default 25 s flight, no warning.
  EXPECT_TRUE(parse_study({{"name", "d"}}).warnings.empty());
  // A 6 s flight: the default 2 s skip after the manoeuvre start at 5 s leaves nothing.
  const Study short_flight =
      parse_study({{"name", "s"}, {"base", {{"scenario", {{"duration", 6.0}}}}}});
  EXPECT_TRUE(
      mentions(short_flight.warnings, "/base/metrics/maneuver_skip", "rms_velocity_error is NaN"))
      << format_issues(short_flight.warnings);
  EXPECT_EQ(short_flight.warnings.size(), 1u) << format_issues(short_flight.warnings);
  // A manoeuvre at 2 s: the hover window [3, 2) is empty.
  const Study early =
      parse_study({{"name", "e"}, {"base", {{"scenario", {{"maneuver_start", 2.0}}}}}});
  EXPECT_TRUE(mentions(early.warnings, "/base/metrics/hover_window_start", "hover window is empty"))
      << format_issues(early.warnings);
  const Study late =
      parse_study({{"name", "l"}, {"base", {{"metrics", {{"window_start", 30.0}}}}}});
  EXPECT_TRUE(mentions(late.warnings, "/base/metrics/window_start", "end of the flight"));
}

// A parameter no variant's flight reads is a warning naming why.
TEST(InertParameters, ParametersThatCannotChangeAnyFlightAreNamed) {
  const json params = {
      {{"pointer", "/wind/gusts/1/peak"}, {"uniform", {{"lower", 1.0}, {"upper", 2.0}}}},
      {{"pointer", "/vehicle/mass"}, {"uniform", {{"lower", 0.9}, {"upper", 1.1}}}},
      {{"pointer", "/motor/inductance"}, {"grid", {1e-5, 2e-5}}},
      {{"pointer", "/integrator/rel_tol"}, {"grid", {1e-8, 1e-9}}},
      {{"pointer", "/controller/velocity_x/kp"}, {"grid", {1.0, 2.0}}},
      {{"pointer", "/vehicle/drag_coeff/0"}, {"grid", {0.5, 1.0}}}};
  const Study s = parse_study({{"name", "inert"},
                               {"parameters", params},
                               {"factors", {{"one_at_a_time", {"gyro", "drag"}}}}});
  EXPECT_TRUE(mentions(s.warnings, "/parameters/0/pointer", "wind factor"))
      << format_issues(s.warnings);
  EXPECT_FALSE(mentions(s.warnings, "/parameters/1/pointer"));
  EXPECT_TRUE(mentions(s.warnings, "/parameters/2/pointer", "quasi-steady"));
  EXPECT_TRUE(mentions(s.warnings, "/parameters/3/pointer", "rk4"));
  EXPECT_TRUE(mentions(s.warnings, "/parameters/4/pointer", "derived"));
  EXPECT_FALSE(mentions(s.warnings, "/parameters/5/pointer"));  // the drag variant uses it
  EXPECT_EQ(s.warnings.size(), 4u) << format_issues(s.warnings);
  // With the wind factor on in a variant the gust parameter matters; varying the integrator kind
  // makes the tolerances matter too.
  json p2 = params;
  p2.push_back({{"pointer", "/integrator/kind"}, {"grid", {"rk4", "dopri5"}}});
  const Study w = parse_study(
      {{"name", "w"}, {"parameters", p2}, {"factors", {{"one_at_a_time", {"wind", "drag"}}}}});
  EXPECT_FALSE(mentions(w.warnings, "/parameters/0/pointer")) << format_issues(w.warnings);
  EXPECT_FALSE(mentions(w.warnings, "/parameters/3/pointer"));
}

// Every preset hovers with a thrust-to-weight of at least 1.5 at its motors' top speed, its gains
// can be placed, and its motors are fast enough for the horizontal loops: no error, and no warning
// but the Crazyflie's: RotorPy's inertia is 1 % outside what a rigid body can have.
TEST(Flyable, EveryPresetHoversWithMarginAndItsControllerCanFlyIt) {
  for (const auto& p : config::vehicle_presets()) {
    SCOPED_TRACE(p.name);
    const auto cfg = config::from_json(json{{"vehicle", {{"preset", p.name}}}});
    std::vector<Issue> errors, warnings;
    check_flyable(cfg, errors, warnings, "/base");
    EXPECT_TRUE(errors.empty()) << format_issues(errors);
    if (std::string(p.name) == "crazyflie") {
      ASSERT_EQ(warnings.size(), 1u) << format_issues(warnings);
      EXPECT_EQ(warnings[0].pointer, "/base/vehicle/inertia/Iyy");
    } else {
      EXPECT_TRUE(warnings.empty()) << format_issues(warnings);
    }
    const double ratio = std::pow(max_rotor_speed(cfg) / hover_rotor_speed(cfg), 2);
    EXPECT_GE(ratio, kMinThrustToWeight);
  }
}

// The matched motors (docs/vehicles.md, "Motors") reach the source's rotor speed limit at
// voltage_max, and their speed loop has the source's time constant at hover.
TEST(Flyable, EachPresetsMotorHasItsSourcesTopSpeedAndTimeConstant) {
  const std::vector<std::pair<const char*, double>> tau{
      {"crazyflie", 0.072}, {"hummingbird", 0.005}, {"px4_sih", 0.05}};
  for (const auto& [name, t] : tau) {
    SCOPED_TRACE(name);
    const auto& p = *config::find_preset(name);
    const double w = model::steady_state_speed(p.motor, p.vehicle, p.motor.voltage_max);
    EXPECT_NEAR(w, p.max_rotor_speed, 1e-9 * p.max_rotor_speed);
    const FlightConfig cfg = config::from_json(json{{"vehicle", {{"preset", name}}}});
    EXPECT_NEAR(model::speed_loop_pole(p.motor, p.vehicle, hover_rotor_speed(cfg)), -1.0 / t,
                1e-9 / t);
  }
}

// The largest real part of the roots of s^4 + a s^3 + a c2 s^2 + a c1 s + a c0 (companion
// matrix eigenvalues): an independent check of the Hurwitz bound.
double largest_real_part(double a, double c2, double c1, double c0) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = -a;
  m(0, 1) = -a * c2;
  m(0, 2) = -a * c1;
  m(0, 3) = -a * c0;
  m(1, 0) = m(2, 1) = m(3, 2) = 1.0;
  return Eigen::EigenSolver<Eigen::Matrix4d>(m).eigenvalues().real().maxCoeff();
}

// Poles -3, -4, -5: c = (60, 47, 12), bound max(47/12, 47^2/(12*47 - 60)) = 2209/504 = 4.383 1/s.
// The loop's roots cross into the right half-plane there.
TEST(Flyable, TheMotorLagBoundIsWhereTheHorizontalLoopLosesStability) {
  const FlightConfig cfg;
  const auto g = control::resolve_gains(cfg.controller, cfg.vehicle);
  const double a_min = slowest_motor_pole(cfg, g);
  EXPECT_NEAR(a_min, 2209.0 / 504.0, 1e-9);
  EXPECT_LT(largest_real_part(a_min * 1.01, 12, 47, 60), 0.0);
  EXPECT_GT(largest_real_part(a_min * 0.99, 12, 47, 60), 0.0);
}

// A motor slowed to a 0.5 s time constant (pole -2 1/s; speed_kd acts as extra inertia) cannot
// carry the horizontal loops: an error at the speed loop; at 1.5 times the bound, a warning.
TEST(Flyable, MotorsTooSlowForTheControllerAreAnErrorAndNearlyTooSlowAWarning) {
  FlightConfig cfg;
  const auto g = control::resolve_gains(cfg.controller, cfg.vehicle);
  const double a_min = slowest_motor_pole(cfg, g);
  const double wh = hover_rotor_speed(cfg);
  const double kr = cfg.motor.torque_constant / cfg.motor.resistance;
  const auto kd_for = [&](double a) {  // speed_kd that puts the hover pole at -a
    return ((kr * (cfg.motor.back_emf + cfg.motor.speed_kp) +
             2 * cfg.vehicle.drag_torque_coeff * wh) /
                a -
            cfg.vehicle.rotor_inertia) /
           kr;
  };
  std::vector<Issue> errors, warnings;
  cfg.motor.speed_kd = kd_for(2.0);
  ASSERT_NEAR(model::speed_loop_pole(cfg.motor, cfg.vehicle, wh), -2.0, 1e-9);
  check_flyable(cfg, errors, warnings, "/base");
  EXPECT_TRUE(mentions(errors, "/base/motor/speed_kp", "unstable")) << format_issues(errors);
  errors.clear();
  cfg.motor.speed_kd = kd_for(1.5 * a_min);
  check_flyable(cfg, errors, warnings, "/base");
  EXPECT_TRUE(errors.empty()) << format_issues(errors);
  EXPECT_TRUE(mentions(warnings, "/base/motor/speed_kp", "stable only")) << format_issues(warnings);
  // Ideal motors have no lag to check.
  warnings.clear();
  cfg.motor.model = MotorModel::ideal;
  check_flyable(cfg, errors, warnings, "/base");
  EXPECT_FALSE(mentions(warnings, "/base/motor/speed_kp"));
}

}  // namespace
}  // namespace quadmc::study
