// The vehicle presets' numbers against their sources (docs/vehicles.md), and how `preset` reads:
// it fills its sections, the fields beside it override, an unknown name is refused with the list.
#include "quadmc/config/presets.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "quadmc/config/json.hpp"
#include "support/tolerance.hpp"

namespace quadmc::config {
namespace {

using nlohmann::json;
using test::tolerance::kRoundOff;

const VehiclePreset& preset(const char* name) {
  const VehiclePreset* p = find_preset(name);
  EXPECT_NE(p, nullptr) << name;
  return *p;
}

double hover_speed(const Vehicle& v) {
  return std::sqrt(v.mass * v.gravity / (4.0 * v.thrust_coeff));
}

// Relative comparison for values of any scale.
void expect_rel(double got, double want, const char* what) {
  EXPECT_NEAR(got, want, kRoundOff * std::fabs(want)) << what;
}

TEST(Presets, TheNamesAndTheirOrderAreFixed) {
  std::vector<std::string> names;
  for (const auto& p : vehicle_presets()) names.emplace_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"paper", "crazyflie", "hummingbird", "px4_sih"}));
  EXPECT_EQ(preset_names(), "\"paper\", \"crazyflie\", \"hummingbird\", \"px4_sih\"");
  EXPECT_EQ(find_preset("Crazyflie"), nullptr);  // names are exact
}

TEST(Presets, PaperIsTheDefaultConfiguration) {
  const auto& p = preset("paper");
  FlightConfig with;
  with.vehicle = p.vehicle;
  with.motor = p.motor;
  with.controller.max_rotor_speed = p.max_rotor_speed;
  with.controller.max_differential = p.max_differential;
  EXPECT_EQ(to_json(with), to_json(FlightConfig{}));
}

// RotorPy crazyflie_params.py: mass 0.03, Ixx = Iyy 1.43e-5, Izz 2.89e-5 (z up -> quadmc Y),
// arm 0.043, k_eta 2.3e-8, k_m 7.8e-10, c_D 0, rotor_speed_max 2500, tau_m 0.072;
// gym-pybullet-drones cf2x.urdf collision cylinder r 0.06, length 0.025.
TEST(Presets, CrazyflieIsRotorPysParameterSet) {
  const auto& p = preset("crazyflie");
  const auto& v = p.vehicle;
  EXPECT_EQ(v.mass, 0.03);
  EXPECT_EQ(v.inertia.Ixx, 1.43e-5);
  EXPECT_EQ(v.inertia.Iyy, 2.89e-5);
  EXPECT_EQ(v.inertia.Izz, 1.43e-5);
  EXPECT_EQ(v.arm_length, 0.043);
  EXPECT_EQ(v.thrust_coeff, 2.3e-8);
  EXPECT_EQ(v.drag_torque_coeff, 7.8e-10);
  EXPECT_EQ(v.drag_coeff, (std::array<double, 3>{0.0, 0.0, 0.0}));
  EXPECT_EQ(v.body_radius, 0.06);
  EXPECT_EQ(v.body_height, 0.025);
  EXPECT_EQ(p.max_rotor_speed, 2500.0);
  // Ours: the paper's J_r scaled by mass and arm^2.
  expect_rel(v.rotor_inertia, 73.9e-6 * 0.03 * (0.043 / 0.24) * (0.043 / 0.24), "J_r");
  EXPECT_EQ(p.motor.voltage_max, 4.2);  // 1S LiPo, charged
}

// RotorPy hummingbird_params.py: mass 0.5, Ixx 3.65e-3, Iyy 3.68e-3 (averaged in the 45 degree
// turn), Izz 7.03e-3, arm 0.17, k_eta 5.57e-6, k_m 1.36e-7, c_Dx = c_Dy 0.5e-2, c_Dz 1e-2,
// rotor radius 0.10, rotor_speed_max 1500, tau_m 0.005; RotorS hummingbird.xacro: rotor mass
// 0.009 kg, body height 0.12 m.
TEST(Presets, HummingbirdIsRotorPysParameterSetWithRotorSsRotor) {
  const auto& p = preset("hummingbird");
  const auto& v = p.vehicle;
  EXPECT_EQ(v.mass, 0.5);
  expect_rel(v.inertia.Ixx, (3.65e-3 + 3.68e-3) / 2, "Ixx");
  expect_rel(v.inertia.Izz, (3.65e-3 + 3.68e-3) / 2, "Izz");
  EXPECT_EQ(v.inertia.Iyy, 7.03e-3);
  EXPECT_EQ(v.arm_length, 0.17);
  EXPECT_EQ(v.thrust_coeff, 5.57e-6);
  EXPECT_EQ(v.drag_torque_coeff, 1.36e-7);
  EXPECT_EQ(v.drag_coeff, (std::array<double, 3>{0.5e-2, 1e-2, 0.5e-2}));
  expect_rel(v.rotor_inertia, 0.009 * 0.2 * 0.2 / 12, "J_r");
  expect_rel(v.body_radius, 0.27, "r");
  EXPECT_EQ(v.body_height, 0.12);
  EXPECT_EQ(p.max_rotor_speed, 1500.0);
  EXPECT_EQ(p.motor.voltage_max, 11.1);  // 3S LiPo, nominal
}

// PX4 sih_params.yaml: SIH_MASS 1, SIH_IXX = SIH_IYY 0.025, SIH_IZZ 0.030, SIH_T_MAX 5 N,
// SIH_Q_MAX 0.1 N m, SIH_L_ROLL = SIH_L_PITCH 0.2 m, SIH_KDV 1 N/(m/s), SIH_T_TAU 0.05 s;
// full throttle at 1000 rad/s as in RotorPy's px4_sihsim_quadx_params.py.
TEST(Presets, Px4SihIsPx4sSihModel) {
  const auto& p = preset("px4_sih");
  const auto& v = p.vehicle;
  EXPECT_EQ(v.mass, 1.0);
  EXPECT_EQ(v.inertia.Ixx, 0.025);
  EXPECT_EQ(v.inertia.Iyy, 0.030);
  EXPECT_EQ(v.inertia.Izz, 0.025);
  expect_rel(v.arm_length, 0.2 * std::sqrt(2.0), "arm");
  EXPECT_EQ(p.max_rotor_speed, 1000.0);
  expect_rel(v.thrust_coeff * 1000.0 * 1000.0, 5.0, "T_MAX");
  expect_rel(v.drag_torque_coeff * 1000.0 * 1000.0, 0.1, "Q_MAX");
  // Roll lever of one rotor about body X of the X frame = arm / sqrt 2 = SIH_L_ROLL.
  expect_rel(v.arm_length / std::sqrt(2.0), 0.2, "L_ROLL");
  // Quadratic drag with SIH's terminal speed m g / KDV.
  const double vt = v.mass * v.gravity / 1.0;
  for (double a : v.drag_coeff) expect_rel(a * vt * vt, v.mass * v.gravity, "terminal speed");
  EXPECT_EQ(p.motor.voltage_max, 14.8);  // 4S LiPo, nominal
}

// Ours for every preset but paper: the differential limit is the paper's share of hover speed,
// and the matched motor's back-EMF is 85 % of the supply at the rotor speed limit.
TEST(Presets, DerivedLimitsAndMotorsFollowTheStatedRules) {
  const double share = 60.0 / hover_speed(Vehicle{});
  for (const auto& p : vehicle_presets()) {
    SCOPED_TRACE(p.name);
    expect_rel(p.max_differential, share * hover_speed(p.vehicle), "max_differential");
    if (std::string(p.name) == "paper") continue;
    const auto& m = p.motor;
    EXPECT_EQ(m.model, MotorModel::bldc);
    expect_rel(m.back_emf * p.max_rotor_speed, 0.85 * m.voltage_max, "back-EMF share");
    EXPECT_EQ(m.torque_constant, m.back_emf);
    expect_rel(m.resistance * p.vehicle.drag_torque_coeff * p.max_rotor_speed * p.max_rotor_speed /
                   m.torque_constant,
               0.15 * m.voltage_max, "resistive share");
    expect_rel(m.inductance / m.resistance, 25e-6, "L/R");
    EXPECT_TRUE(m.speed_feedforward);
    EXPECT_GE(m.speed_kp, 0.0);
    EXPECT_GE(m.speed_kd, 0.0);
  }
}

TEST(Presets, APresetFillsItsSectionsAndFieldsBesideItOverride) {
  const auto& cf = preset("crazyflie");
  const auto cfg = from_json(json{{"vehicle", {{"preset", "crazyflie"}, {"mass", 0.032}}}});
  EXPECT_EQ(cfg.vehicle.mass, 0.032);
  EXPECT_EQ(cfg.vehicle.thrust_coeff, cf.vehicle.thrust_coeff);
  EXPECT_EQ(cfg.vehicle.inertia.Iyy, cf.vehicle.inertia.Iyy);
  EXPECT_EQ(cfg.motor.resistance, cf.motor.resistance);
  EXPECT_EQ(cfg.controller.max_rotor_speed, 2500.0);
  EXPECT_EQ(cfg.controller.max_differential, cf.max_differential);
  EXPECT_EQ(cfg.controller.horizontal_poles, Controller{}.horizontal_poles);  // the rest stays
  // An explicit controller limit beats the preset's; motor.preset picks another motor.
  const auto mixed = from_json(json{{"vehicle", {{"preset", "crazyflie"}}},
                                    {"motor", {{"preset", "paper"}, {"voltage_max", 24.0}}},
                                    {"controller", {{"max_rotor_speed", 2400.0}}}});
  EXPECT_EQ(mixed.controller.max_rotor_speed, 2400.0);
  EXPECT_EQ(mixed.motor.resistance, Motor{}.resistance);
  EXPECT_EQ(mixed.motor.voltage_max, 24.0);
  EXPECT_EQ(mixed.vehicle.mass, cf.vehicle.mass);
}

// The canonical form stores values, not the preset's name: reading it back over the defaults
// gives the same configuration whatever a later preset table says.
TEST(Presets, TheWrittenFormHoldsTheValuesAndReadsBackExactly) {
  for (const auto& p : vehicle_presets()) {
    SCOPED_TRACE(p.name);
    const auto cfg = from_json(json{{"vehicle", {{"preset", p.name}}}});
    const json j = to_json(cfg);
    EXPECT_FALSE(j["vehicle"].contains("preset"));
    EXPECT_FALSE(j["motor"].contains("preset"));
    EXPECT_EQ(to_json(from_json(json::parse(j.dump()))), j);
    FlightConfig expanded;
    expanded.vehicle = p.vehicle;
    expanded.motor = p.motor;
    EXPECT_EQ(j["vehicle"], to_json(expanded)["vehicle"]);
    EXPECT_EQ(j["motor"], to_json(expanded)["motor"]);
  }
}

TEST(Presets, AnUnknownOrMistypedPresetIsRefusedWithTheList) {
  std::vector<Issue> issues;
  (void)read_flight_config(json{{"vehicle", {{"preset", "crazyfly"}}}, {"motor", {{"preset", 3}}}},
                           issues, "/base");
  ASSERT_EQ(issues.size(), 2u) << format_issues(issues);
  EXPECT_EQ(issues[0].pointer, "/base/vehicle/preset");
  EXPECT_NE(issues[0].message.find("found \"crazyfly\""), std::string::npos) << issues[0].message;
  EXPECT_NE(issues[0].message.find(preset_names()), std::string::npos) << issues[0].message;
  EXPECT_EQ(issues[1].pointer, "/base/motor/preset");
  EXPECT_NE(issues[1].message.find("found 3"), std::string::npos) << issues[1].message;
  // A misspelt key is suggested like any other.
  issues.clear();
  (void)read_flight_config(json{{"vehicle", {{"presett", "paper"}}}}, issues);
  ASSERT_EQ(issues.size(), 1u) << format_issues(issues);
  EXPECT_NE(issues[0].message.find("did you mean \"preset\""), std::string::npos)
      << issues[0].message;
}

}  // namespace
}  // namespace quadmc::config
