// The vehicle presets (presets.hpp). Every number's source, and the conversion into quadmc's
// frame, is in docs/vehicles.md; tests/engine/config/presets_test.cpp pins them.
#include "quadmc/config/presets.hpp"

#include <array>
#include <cmath>

namespace quadmc::config {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;
// Share of the supply voltage that is back-EMF at the top speed (ours, from the paper's motor).
constexpr double kBackEmfShare = 0.85;
// L/R of the paper's motor (15 uH / 0.6 ohm); the inductance is never used (docs/model.md).
constexpr double kElectricalTimeConstant = 25e-6;

double hover_speed(const Vehicle& v) {
  return std::sqrt(v.mass * v.gravity / (kRotors * v.thrust_coeff));
}

// The paper's differential limit as a share of its hover speed (60 rad/s of 213.5).
double differential_limit(const Vehicle& v) {
  const Vehicle paper;
  return Controller{}.max_differential / hover_speed(paper) * hover_speed(v);
}

// The rotor inertia of the paper's vehicle scaled by mass and arm length squared (ours, for
// sources that give none): J_r ~ m_rotor r^2 with rotor mass ~ vehicle mass and radius ~ arm.
double scaled_rotor_inertia(double mass, double arm_length) {
  const Vehicle paper;
  const double s = arm_length / paper.arm_length;
  return paper.rotor_inertia * (mass / paper.mass) * s * s;
}

VehiclePreset paper() {
  return {"paper", Vehicle{}, Motor{}, Controller{}.max_rotor_speed, Controller{}.max_differential};
}

// Crazyflie 2.x: RotorPy's crazyflie_params.py (mass, inertia, arm, k_eta, k_m, tau_m,
// rotor_speed_max, c_D = 0); gym-pybullet-drones' cf2x.urdf collision cylinder for the wind body.
VehiclePreset crazyflie() {
  Vehicle v;
  v.mass = 0.03;
  v.inertia = {1.43e-5, 2.89e-5, 1.43e-5};  // source (x, y, z up) -> quadmc (X, Y up, Z)
  v.arm_length = 0.043;                     // centre to rotor; X layout flown as "+"
  v.thrust_coeff = 2.3e-8;
  v.drag_torque_coeff = 7.8e-10;
  v.rotor_inertia = scaled_rotor_inertia(v.mass, v.arm_length);
  v.drag_coeff = {0.0, 0.0, 0.0};
  v.body_radius = 0.06;
  v.body_height = 0.025;
  const double speed_max = 2500.0;
  return {"crazyflie", v, matched_bldc(v, 4.2, speed_max, 0.072), speed_max, differential_limit(v)};
}

// AscTec Hummingbird: RotorPy's hummingbird_params.py (mass, inertia, arm, k_eta, k_m, c_D,
// tau_m, rotor_speed_max, rotor_radius); RotorS' hummingbird.xacro (rotor mass, body height).
VehiclePreset hummingbird() {
  Vehicle v;
  v.mass = 0.5;
  // In-plane moments 3.65e-3 and 3.68e-3 averaged: the 45 degree turn of the X layout to "+"
  // mixes them (the product of inertia of 1.5e-5 it creates is dropped).
  v.inertia = {3.665e-3, 7.03e-3, 3.665e-3};
  v.arm_length = 0.17;
  v.thrust_coeff = 5.57e-6;
  v.drag_torque_coeff = 1.36e-7;
  // RotorS' 9 g rotor as a slender blade across the 0.2 m diameter: m (2 r)^2 / 12.
  v.rotor_inertia = 0.009 * 0.2 * 0.2 / 12.0;
  v.drag_coeff = {0.5e-2, 1e-2, 0.5e-2};  // c_Dx, c_Dz (shaft), c_Dy
  v.body_radius = 0.17 + 0.10;            // arm + rotor radius: the disc the rotors sweep
  v.body_height = 0.12;
  const double speed_max = 1500.0;
  return {"hummingbird", v, matched_bldc(v, 11.1, speed_max, 0.005), speed_max,
          differential_limit(v)};
}

// A 1 kg PX4-class quad as PX4's SIH model (sih_params.yaml): SIH_MASS, SIH_I*, SIH_T_MAX,
// SIH_Q_MAX, SIH_L_ROLL = SIH_L_PITCH, SIH_KDV, SIH_T_TAU. SIH has no rotor speed: RotorPy's
// px4_sihsim_quadx_params.py puts full throttle at 1000 rad/s, so b = T_MAX / 1000^2.
VehiclePreset px4_sih() {
  Vehicle v;
  v.mass = 1.0;
  v.inertia = {0.025, 0.030, 0.025};
  const double lever = 0.2;       // SIH_L_ROLL: moment arm about each body axis of the X
  v.arm_length = lever * kSqrt2;  // centre to rotor, 0.283 m
  const double speed_max = 1000.0;
  v.thrust_coeff = 5.0 / (speed_max * speed_max);       // SIH_T_MAX = 5 N
  v.drag_torque_coeff = 0.1 / (speed_max * speed_max);  // SIH_Q_MAX = 0.1 N m
  v.rotor_inertia = scaled_rotor_inertia(v.mass, v.arm_length);
  // SIH's linear drag KDV = 1 N/(m/s) as a quadratic one with the same terminal speed
  // m g / KDV: A = KDV^2 / (m g).
  const double kdv = 1.0;
  const double a = kdv * kdv / (v.mass * v.gravity);
  v.drag_coeff = {a, a, a};
  const Vehicle paper;
  v.body_radius = paper.body_radius * v.arm_length / paper.arm_length;
  v.body_height = paper.body_height * v.arm_length / paper.arm_length;
  return {"px4_sih", v, matched_bldc(v, 14.8, speed_max, 0.05), speed_max, differential_limit(v)};
}

}  // namespace

Motor matched_bldc(const Vehicle& v, double voltage_max, double speed_max, double time_constant) {
  Motor m;
  m.model = MotorModel::bldc;
  m.voltage_max = voltage_max;
  m.back_emf = kBackEmfShare * voltage_max / speed_max;
  m.torque_constant = m.back_emf;  // SI units, no gear: k_M = k_e
  // R d w^2 / k_M takes the rest of the voltage at speed_max.
  m.resistance = (1.0 - kBackEmfShare) * voltage_max * m.torque_constant /
                 (v.drag_torque_coeff * speed_max * speed_max);
  m.inductance = kElectricalTimeConstant * m.resistance;
  const double kr = m.torque_constant / m.resistance;
  const double wh = hover_speed(v);
  // Pole -(kr (k_e + kp) + 2 d w_h) / (J_r + kr kd) at hover (motor.hpp: speed_loop_pole).
  const double bare = kr * m.back_emf + 2.0 * v.drag_torque_coeff * wh;
  m.speed_kp = 0.0;
  m.speed_kd = 0.0;
  if (bare * time_constant > v.rotor_inertia)
    m.speed_kd = (bare * time_constant - v.rotor_inertia) / kr;
  else
    m.speed_kp = (v.rotor_inertia / time_constant - bare) / kr;
  m.speed_feedforward = true;
  return m;
}

std::span<const VehiclePreset> vehicle_presets() {
  static const std::array<VehiclePreset, 4> all{paper(), crazyflie(), hummingbird(), px4_sih()};
  return all;
}

const VehiclePreset* find_preset(std::string_view name) {
  for (const auto& p : vehicle_presets())
    if (name == p.name) return &p;
  return nullptr;
}

std::string preset_names() {
  std::string out;
  for (const auto& p : vehicle_presets())
    out += (out.empty() ? "\"" : ", \"") + std::string(p.name) + "\"";
  return out;
}

}  // namespace quadmc::config
