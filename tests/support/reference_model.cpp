#include "support/reference_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadmc/model/wind.hpp"

namespace quadmc::reference {

using model::MotorPoint;

MotorPoint motor_at_voltage(const Motor& m, const Vehicle& v, double w, double U) {
  MotorPoint p;
  p.voltage = std::clamp(U, 0.0, m.voltage_max);
  p.saturated = p.voltage != U;
  p.current = (p.voltage - m.back_emf * w) / m.resistance;
  p.accel =
      (m.torque_constant * p.current - v.drag_torque_coeff * w * std::abs(w)) / v.rotor_inertia;
  return p;
}

MotorPoint bldc(const Motor& m, const Vehicle& v, double w, double w_cmd) {
  const double ff = m.speed_feedforward ? m.back_emf * w_cmd + m.resistance * v.drag_torque_coeff *
                                                                   w_cmd * w_cmd / m.torque_constant
                                        : 0.0;
  const double u0 = ff + m.speed_kp * (w_cmd - w);
  // J_r w_dot = (k_M / R) (u0 - kd w_dot - k_e w) - d w|w|, solved for w_dot.
  const double kr = m.torque_constant / m.resistance;
  const double w_dot = (kr * (u0 - m.back_emf * w) - v.drag_torque_coeff * w * std::abs(w)) /
                       (v.rotor_inertia + kr * m.speed_kd);
  const double U = u0 - m.speed_kd * w_dot;
  if (U >= 0.0 && U <= m.voltage_max) {
    return MotorPoint{U, (U - m.back_emf * w) / m.resistance, w_dot, false};
  }
  return motor_at_voltage(m, v, w, U);
}

MotorPoint ideal(const Motor& m, const Vehicle& v, double w) {
  const double drag_torque = v.drag_torque_coeff * w * w;
  return MotorPoint{m.back_emf * w + m.resistance * drag_torque / m.torque_constant,
                    drag_torque / m.torque_constant, 0.0, false};
}

double total_thrust(const Vehicle& v, const RotorArray& w) {
  double sum = 0.0;
  for (double wk : w) sum += wk * wk;
  return v.thrust_coeff * sum;
}

Eigen::Vector3d rotor_torque(const Vehicle& v, const RotorArray& w) {
  const double bl = v.thrust_coeff * v.arm_length;
  return {bl * (w[3] * w[3] - w[1] * w[1]),
          v.drag_torque_coeff * (w[1] * w[1] + w[3] * w[3] - w[0] * w[0] - w[2] * w[2]),
          bl * (w[2] * w[2] - w[0] * w[0])};
}

double net_rotor_speed(const RotorArray& w) {
  return w[0] - w[1] + w[2] - w[3];
}

Eigen::Vector3d gyro_torque(const Vehicle& v, const Eigen::Vector3d& omega, double Wr) {
  return -omega.cross(Eigen::Vector3d(0.0, v.rotor_inertia * Wr, 0.0));
}

Eigen::Vector3d rotor_accel_torque(const Vehicle& v, double Wr_dot) {
  return {0.0, -v.rotor_inertia * Wr_dot, 0.0};
}

double effective_area(const Vehicle& v, const Eigen::Vector3d& n, const Eigen::Vector3d& e) {
  const double c = std::min(std::abs(n.dot(e)), 1.0);
  const double r = v.body_radius;
  return v.fill_base * std::numbers::pi * r * r * c +
         v.fill_lateral * std::numbers::pi * r * v.body_height * std::sqrt(1.0 - c * c);
}

Eigen::Vector3d wind_force_inertial(const Vehicle& v, const Wind& w, const Eigen::Vector3d& n,
                                    const Eigen::Vector3d& v_wind) {
  const double speed = v_wind.norm();
  if (speed == 0.0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d e = v_wind / speed;
  return w.pressure_coeff * effective_area(v, n, e) * speed * speed * e;
}

Eigen::Vector4d quaternion_derivative(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega) {
  const Eigen::Quaterniond d = q * Eigen::Quaterniond(0.0, omega.x(), omega.y(), omega.z());
  return 0.5 * Eigen::Vector4d(d.w(), d.x(), d.y(), d.z());
}

namespace {

// The mean wind at (t, y) with std::pow for the profile (eq 19).
Eigen::Vector3d mean_wind_at(const Wind& w, double t, double y) {
  const double profile = y <= 0.0 ? 0.0 : std::pow(y / w.profile_ref_altitude, w.profile_exponent);
  return model::gust_speed(w, t) * profile * model::wind_direction(w);
}

}  // namespace

model::StateVector derivative(const FlightConfig& cfg, const Factors& f, double t,
                              const model::StateVector& x, const model::Inputs& u,
                              model::Outputs* out) {
  const Vehicle& veh = cfg.vehicle;
  const Eigen::Quaterniond q = model::attitude(x);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();  // body -> inertial
  const Eigen::Vector3d V = model::velocity_body(x);
  const Eigen::Vector3d Om = model::omega_body(x);
  const RotorArray w = model::rotor_speeds(x);

  RotorArray w_dot{}, volt{}, amp{};
  for (int k = 0; k < kRotors; ++k) {
    const MotorPoint p = cfg.motor.model == MotorModel::ideal
                             ? ideal(cfg.motor, veh, w[k])
                             : bldc(cfg.motor, veh, w[k], u.rotor_speed_cmd[k]);
    w_dot[k] = p.accel;
    volt[k] = p.voltage;
    amp[k] = p.current;
  }

  const double m = veh.mass;
  Eigen::Vector3d F = R.transpose() * Eigen::Vector3d(0.0, -m * veh.gravity, 0.0);
  F.y() += total_thrust(veh, w);
  if (f.drag) {
    for (int i = 0; i < 3; ++i) F[i] -= veh.drag_coeff[i] * std::abs(V[i]) * V[i];
  }
  const Eigen::Vector3d v_wind =
      mean_wind_at(cfg.wind, t, x[model::idx::position + 1]) + u.turbulence;
  if (f.wind) F += R.transpose() * wind_force_inertial(veh, cfg.wind, R.col(1), v_wind);
  if (f.centripetal) F -= Om.cross(m * V);

  const Eigen::Vector3d I(veh.inertia.Ixx, veh.inertia.Iyy, veh.inertia.Izz);
  Eigen::Vector3d M = rotor_torque(veh, w);
  if (f.gyro) M += gyro_torque(veh, Om, net_rotor_speed(w));
  if (f.rotor_inertia) M += rotor_accel_torque(veh, net_rotor_speed(w_dot));
  if (f.centripetal) M -= Om.cross(I.cwiseProduct(Om));

  model::StateVector dx;
  dx.segment<3>(model::idx::position) = R * V;
  dx.segment<3>(model::idx::velocity) = F / m;
  dx.segment<4>(model::idx::attitude) = quaternion_derivative(q, Om);
  dx.segment<3>(model::idx::omega) = M.cwiseQuotient(I);
  for (int k = 0; k < kRotors; ++k) dx[model::idx::rotor_speed + k] = w_dot[k];
  if (out) {
    out->motor_voltage = volt;
    out->motor_current = amp;
    out->wind_inertial = v_wind;
    out->force_body = F;
    out->torque_body = M;
  }
  return dx;
}

}  // namespace quadmc::reference
