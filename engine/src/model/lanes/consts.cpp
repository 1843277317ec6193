// The constants the kernel reads, worked out once per flight from the configuration.
#include "consts.hpp"

#include <numbers>

#include "quadmc/model/turbulence.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::model::lanes {

void set_motor_lane(Consts& k, int l, const Motor& m, const Vehicle& v) {
  k.ideal = m.model == MotorModel::ideal;
  k.feedforward = m.speed_feedforward;
  k.drag_torque_coeff[l] = v.drag_torque_coeff;
  k.rotor_inertia[l] = v.rotor_inertia;
  k.inv_rotor_inertia[l] = 1.0 / v.rotor_inertia;
  k.back_emf[l] = m.back_emf;
  k.torque_constant[l] = m.torque_constant;
  k.speed_kp[l] = m.speed_kp;
  k.speed_kd[l] = m.speed_kd;
  k.voltage_max[l] = m.voltage_max;
  k.inv_resistance[l] = 1.0 / m.resistance;
  k.inv_torque_constant[l] = 1.0 / m.torque_constant;
  k.kr[l] = m.torque_constant / m.resistance;
  k.inv_bldc_den[l] = 1.0 / (v.rotor_inertia + k.kr[l] * m.speed_kd);
  k.ff_coeff[l] = m.resistance * v.drag_torque_coeff;
}

void set_lane(Consts& k, int l, const FlightConfig& cfg, const Plant& plant) {
  const Vehicle& v = cfg.vehicle;
  set_motor_lane(k, l, cfg.motor, v);
  k.mass[l] = v.mass;
  k.gravity[l] = v.gravity;
  k.thrust_coeff[l] = v.thrust_coeff;
  k.arm_thrust[l] = v.thrust_coeff * v.arm_length;
  k.inertia[0][l] = v.inertia.Ixx;
  k.inertia[1][l] = v.inertia.Iyy;
  k.inertia[2][l] = v.inertia.Izz;
  k.inv_mass[l] = 1.0 / v.mass;
  for (int i = 0; i < 3; ++i) k.inv_inertia[i][l] = 1.0 / k.inertia[i][l];
  for (int i = 0; i < 3; ++i) k.drag[i][l] = v.drag_coeff[i];
  k.pressure_coeff[l] = cfg.wind.pressure_coeff;
  const double r = v.body_radius;
  k.area_base[l] = v.fill_base * std::numbers::pi * r * r;
  k.area_lateral[l] = v.fill_lateral * std::numbers::pi * r * v.body_height;
  for (int i = 0; i < 3; ++i) k.direction[i][l] = plant.wind.direction()[i];
  k.profile_ref_altitude[l] = cfg.wind.profile_ref_altitude;
  k.profile_exponent[l] = cfg.wind.profile_exponent;
  k.min_airspeed[l] = cfg.wind.turbulence.min_airspeed;
  k.min_altitude[l] = cfg.wind.turbulence.min_altitude;
  k.sigma_w[l] = turbulence::altitude_scales(cfg.wind.turbulence, 0.0).sigma_w;
}

void set_factors(double* factors, int lane, int width, const Factors& f) {
  const bool on[kFactorCount] = {f.centripetal, f.gyro, f.drag, f.wind, f.rotor_inertia};
  for (int i = 0; i < kFactorCount; ++i) factors[i * width + lane] = on[i] ? 1.0 : 0.0;
}

Consts consts_of(const FlightConfig& cfg, const Plant& plant) {
  Consts k{};
  for (int l = 0; l < kMaxLanes; ++l) set_lane(k, l, cfg, plant);
  return k;
}

}  // namespace quadmc::model::lanes
