#include "quadmc/model/dynamics.hpp"

#include "quadmc/model/motor.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/rotors.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::model {

void motor_outputs(const FlightConfig& cfg, const StateVector& x, const Inputs& u, Outputs& out) {
  const RotorArray w = rotor_speeds(x);
  const bool is_ideal = cfg.motor.model == MotorModel::ideal;
  for (int k = 0; k < kRotors; ++k) {
    const MotorPoint p = is_ideal ? ideal(cfg.motor, cfg.vehicle, w[k])
                                  : bldc(cfg.motor, cfg.vehicle, w[k], u.rotor_speed_cmd[k]);
    out.motor_voltage[k] = p.voltage;
    out.motor_current[k] = p.current;
  }
}

Eigen::Vector3d ambient_wind(const Plant& p, double t, const StateVector& x, const Inputs& u) {
  return p.wind.at(t, x[idx::position + 1]) + u.turbulence;
}

StateVector derivative(const FlightConfig& cfg, const Factors& f, double t, const StateVector& x,
                       const Inputs& u, Outputs* out) {
  return derivative(Plant(cfg), f, t, x, u, out);
}

// flatten: one body for the whole right-hand side (LTO alone leaves the motor law and the wind
// as calls); 8% fewer instructions per step, and no value changes (-ffp-contract=off).
[[gnu::flatten]] StateVector derivative(const Plant& plant, const Factors& f, double t,
                                        const StateVector& x, const Inputs& u, Outputs* out) {
  const FlightConfig& cfg = plant.cfg;
  const Vehicle& veh = cfg.vehicle;
  // Factor switches as 0/1 multipliers: the same arithmetic runs for every variant.
  const double C = f.centripetal ? 1.0 : 0.0;
  const double G = f.gyro ? 1.0 : 0.0;
  const double D = f.drag ? 1.0 : 0.0;
  const double W = f.wind ? 1.0 : 0.0;
  const double Rr = f.rotor_inertia ? 1.0 : 0.0;

  const Eigen::Quaterniond q = attitude(x);
  const Eigen::Matrix3d R = rotation_of(q);  // R_t, body -> inertial
  const Eigen::Vector3d V = velocity_body(x);
  const Eigen::Vector3d Om = omega_body(x);
  const RotorArray w = rotor_speeds(x);

  // Motors: rotor accelerations, voltages, currents.
  RotorArray w_dot{};
  RotorArray volt{};
  RotorArray amp{};
  const bool is_ideal = cfg.motor.model == MotorModel::ideal;
  for (int k = 0; k < kRotors; ++k) {
    const MotorPoint p =
        is_ideal ? ideal(cfg.motor, veh, w[k]) : bldc(cfg.motor, veh, w[k], u.rotor_speed_cmd[k]);
    w_dot[k] = p.accel;
    volt[k] = p.voltage;
    amp[k] = p.current;
  }

  // Forces, body frame.
  const double m = veh.mass;
  const Eigen::Vector3d F_G = R.transpose() * Eigen::Vector3d(0.0, -m * veh.gravity, 0.0);
  const Eigen::Vector3d F_T(0.0, total_thrust(veh, w), 0.0);
  const Eigen::Vector3d& A = Eigen::Vector3d::Map(veh.drag_coeff.data());
  const Eigen::Vector3d F_drag = -(A.array() * V.array().abs() * V.array()).matrix();
  const Eigen::Vector3d v_wind = ambient_wind(plant, t, x, u);
  const Eigen::Vector3d n = R.col(1);  // rotor axis R_t e_y in the inertial frame
  const Eigen::Vector3d F_wind = R.transpose() * wind_force_inertial(veh, cfg.wind, n, v_wind);
  const Eigen::Vector3d F = F_G + F_T + D * F_drag + W * F_wind;

  // Torques, body frame.
  const Eigen::Vector3d I(veh.inertia.Ixx, veh.inertia.Iyy, veh.inertia.Izz);
  const double Wr = net_rotor_speed(w);
  const double Wr_dot = net_rotor_speed(w_dot);
  const Eigen::Vector3d M =
      rotor_torque(veh, w) + G * gyro_torque(veh, Om, Wr) + Rr * rotor_accel_torque(veh, Wr_dot);

  StateVector dx;
  dx.segment<3>(idx::position) = R * V;
  // Divisions by constants as products with their reciprocals (numerics 5, as the kernel).
  dx.segment<3>(idx::velocity) = (F + C * (-Om.cross(m * V))) * (1.0 / m);
  dx.segment<4>(idx::attitude) = quaternion_derivative(q, Om);
  const Eigen::Vector3d IOm = I.cwiseProduct(Om);
  const Eigen::Vector3d inv_I(1.0 / I[0], 1.0 / I[1], 1.0 / I[2]);
  dx.segment<3>(idx::omega) = (M + C * (-Om.cross(IOm))).cwiseProduct(inv_I);
  for (int k = 0; k < kRotors; ++k) dx[idx::rotor_speed + k] = w_dot[k];

  if (out) {
    out->motor_voltage = volt;
    out->motor_current = amp;
    out->wind_inertial = v_wind;
    out->force_body = F + C * (-Om.cross(m * V));
    out->torque_body = M + C * (-Om.cross(IOm));
  }
  return dx;
}

}  // namespace quadmc::model
