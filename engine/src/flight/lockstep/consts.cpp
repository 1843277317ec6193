// The constants a lockstep kernel reads, worked out once per flight from the configuration.
#include "consts.hpp"

#include <cmath>
#include <numbers>

#include "quadmc/model/wind.hpp"

namespace quadmc::flight {
namespace {

// The scalar path's pow, out of line so the kernels call exactly it, lane by lane.
double scalar_pow(double a, double b) {
  return std::pow(a, b);
}

}  // namespace

lockstep::Consts lockstep::consts_of(const FlightConfig& cfg, const model::Plant& plant) {
  const Vehicle& v = cfg.vehicle;
  const Motor& m = cfg.motor;
  lockstep::Consts k{};
  k.mass = v.mass;
  k.gravity = v.gravity;
  k.thrust_coeff = v.thrust_coeff;
  k.arm_thrust = v.thrust_coeff * v.arm_length;
  k.drag_torque_coeff = v.drag_torque_coeff;
  k.rotor_inertia = v.rotor_inertia;
  k.inertia[0] = v.inertia.Ixx;
  k.inertia[1] = v.inertia.Iyy;
  k.inertia[2] = v.inertia.Izz;
  for (int i = 0; i < 3; ++i) k.drag[i] = v.drag_coeff[i];
  k.ideal = m.model == MotorModel::ideal;
  k.feedforward = m.speed_feedforward;
  k.back_emf = m.back_emf;
  k.resistance = m.resistance;
  k.torque_constant = m.torque_constant;
  k.speed_kp = m.speed_kp;
  k.speed_kd = m.speed_kd;
  k.voltage_max = m.voltage_max;
  k.kr = m.torque_constant / m.resistance;
  k.bldc_den = v.rotor_inertia + k.kr * m.speed_kd;
  k.ff_coeff = m.resistance * v.drag_torque_coeff;
  k.pressure_coeff = cfg.wind.pressure_coeff;
  const double r = v.body_radius;
  k.area_base = v.fill_base * std::numbers::pi * r * r;
  k.area_lateral = v.fill_lateral * std::numbers::pi * r * v.body_height;
  for (int i = 0; i < 3; ++i) k.direction[i] = plant.wind.direction()[i];
  k.profile_ref_altitude = cfg.wind.profile_ref_altitude;
  k.profile_exponent = cfg.wind.profile_exponent;
  k.pow = &scalar_pow;
  return k;
}

}  // namespace quadmc::flight
