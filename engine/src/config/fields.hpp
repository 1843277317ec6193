#pragma once
// Private to engine/src/config: the field lists, the single place that names each parameter
// struct's JSON keys, and the enum name tables. Writing and reading both go through these, so a
// field cannot be written but not read.

#include <array>
#include <string>
#include <utility>

#include "quadmc/config/params.hpp"

namespace quadmc::config {

// ---- field lists: the single place that names each struct's JSON keys ------------------------
// Writing and reading both go through these, so a field cannot be written but not read.

template <class V>
void fields(V& v, Inertia& x) {
  v("Ixx", x.Ixx);
  v("Iyy", x.Iyy);
  v("Izz", x.Izz);
}
template <class V>
void fields(V& v, Vehicle& x) {
  v("mass", x.mass);
  v("inertia", x.inertia);
  v("arm_length", x.arm_length);
  v("thrust_coeff", x.thrust_coeff);
  v("drag_torque_coeff", x.drag_torque_coeff);
  v("rotor_inertia", x.rotor_inertia);
  v("drag_coeff", x.drag_coeff);
  v("gravity", x.gravity);
  v("body_radius", x.body_radius);
  v("body_height", x.body_height);
  v("fill_lateral", x.fill_lateral);
  v("fill_base", x.fill_base);
}
template <class V>
void fields(V& v, Motor& x) {
  v("model", x.model);
  v("resistance", x.resistance);
  v("inductance", x.inductance);
  v("back_emf", x.back_emf);
  v("torque_constant", x.torque_constant);
  v("voltage_max", x.voltage_max);
  v("speed_kp", x.speed_kp);
  v("speed_kd", x.speed_kd);
  v("speed_feedforward", x.speed_feedforward);
}
template <class V>
void fields(V& v, GustStep& x) {
  v("start", x.start);
  v("peak", x.peak);
  v("duration", x.duration);
}
template <class V>
void fields(V& v, Turbulence& x) {
  v("enabled", x.enabled);
  v("w20", x.w20);
  v("min_altitude", x.min_altitude);
  v("min_airspeed", x.min_airspeed);
}
template <class V>
void fields(V& v, Wind& x) {
  v("initial_speed", x.initial_speed);
  v("gusts", x.gusts);
  v("max_speed", x.max_speed);
  v("direction", x.direction);
  v("profile_ref_altitude", x.profile_ref_altitude);
  v("profile_exponent", x.profile_exponent);
  v("pressure_coeff", x.pressure_coeff);
  v("turbulence", x.turbulence);
}
template <class V>
void fields(V& v, Sinusoid& x) {
  v("amplitude", x.amplitude);
  v("frequency", x.frequency);
  v("phase", x.phase);
}
template <class V>
void fields(V& v, AxisCommand& x) {
  v("constant", x.constant);
  v("sines", x.sines);
}
template <class V>
void fields(V& v, Scenario& x) {
  v("duration", x.duration);
  v("hover_altitude", x.hover_altitude);
  v("maneuver_start", x.maneuver_start);
  v("velocity", x.velocity);
  v("desired_yaw", x.desired_yaw);
}
template <class V>
void fields(V& v, PDD2Gains& x) {
  v("kp", x.kp);
  v("kd", x.kd);
  v("kdd", x.kdd);
}
template <class V>
void fields(V& v, Controller& x) {
  v("rate_hz", x.rate_hz);
  v("derive_gains", x.derive_gains);
  v("horizontal_poles", x.horizontal_poles);
  v("vertical_pole", x.vertical_pole);
  v("altitude_poles", x.altitude_poles);
  v("yaw_poles", x.yaw_poles);
  v("altitude", x.altitude);
  v("velocity_x", x.velocity_x);
  v("velocity_y", x.velocity_y);
  v("velocity_z", x.velocity_z);
  v("yaw", x.yaw);
  v("max_climb_rate", x.max_climb_rate);
  v("max_differential", x.max_differential);
  v("max_rotor_speed", x.max_rotor_speed);
  v("tilt_compensation", x.tilt_compensation);
  v("derivative", x.derivative);
  v("derivative_cutoff", x.derivative_cutoff);
  v("derivative_damping", x.derivative_damping);
}
template <class V>
void fields(V& v, Integrator& x) {
  v("kind", x.kind);
  v("dt", x.dt);
  v("rel_tol", x.rel_tol);
  v("abs_tol", x.abs_tol);
}
template <class V>
void fields(V& v, MetricWindows& x) {
  v("window_start", x.window_start);
  v("hover_window_start", x.hover_window_start);
  v("maneuver_skip", x.maneuver_skip);
}
template <class V>
void fields(V& v, FlightConfig& x) {
  v("vehicle", x.vehicle);
  v("motor", x.motor);
  v("wind", x.wind);
  v("controller", x.controller);
  v("scenario", x.scenario);
  v("integrator", x.integrator);
  v("metrics", x.metrics);
}
template <class V>
void fields(V& v, Factors& x) {
  v("gyro", x.gyro);
  v("centripetal", x.centripetal);
  v("drag", x.drag);
  v("wind", x.wind);
  v("rotor_inertia", x.rotor_inertia);
}

// ---- enums ------------------------------------------------------------------------------------

template <class E>
struct EnumNames;
template <>
struct EnumNames<MotorModel> {
  static constexpr std::array<std::pair<MotorModel, const char*>, 2> table{
      {{MotorModel::bldc, "bldc"}, {MotorModel::ideal, "ideal"}}};
};
template <>
struct EnumNames<DerivativeKind> {
  static constexpr std::array<std::pair<DerivativeKind, const char*>, 2> table{
      {{DerivativeKind::raw, "raw"}, {DerivativeKind::filtered, "filtered"}}};
};
template <>
struct EnumNames<IntegratorKind> {
  static constexpr std::array<std::pair<IntegratorKind, const char*>, 2> table{
      {{IntegratorKind::rk4, "rk4"}, {IntegratorKind::dopri5, "dopri5"}}};
};

template <class E>
inline std::string enum_name(E e) {
  for (const auto& [value, name] : EnumNames<E>::table)
    if (value == e) return name;
  return "unknown";
}

}  // namespace quadmc::config
