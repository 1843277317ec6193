#include "quadmc/model/motor.hpp"

#include <algorithm>
#include <cmath>

// A division by a configuration constant is a product with its reciprocal (numerics 5): the
// lockstep kernel works the reciprocals out once per flight and gets the same bits.

namespace quadmc::model {

double steady_state_voltage(const Motor& m, const Vehicle& v, double w) {
  return m.back_emf * w + m.resistance * v.drag_torque_coeff * w * w * (1.0 / m.torque_constant);
}

double steady_state_speed(const Motor& m, const Vehicle& v, double U) {
  // d w^2 + (k_M k_e / R) w - k_M U / R = 0; the stable form of the positive root avoids
  // cancellation when d is small.
  const double a = v.drag_torque_coeff;
  const double b = m.torque_constant * m.back_emf / m.resistance;
  const double c = m.torque_constant * U / m.resistance;
  if (c <= 0.0) return 0.0;
  return 2.0 * c / (b + std::sqrt(b * b + 4.0 * a * c));
}

double speed_loop_pole(const Motor& m, const Vehicle& v, double w) {
  const double kr = m.torque_constant / m.resistance;
  return -(kr * (m.back_emf + m.speed_kp) + 2.0 * v.drag_torque_coeff * w) /
         (v.rotor_inertia + kr * m.speed_kd);
}

MotorPoint motor_at_voltage(const Motor& m, const Vehicle& v, double w, double U) {
  MotorPoint p;
  p.voltage = std::clamp(U, 0.0, m.voltage_max);
  p.saturated = p.voltage != U;
  p.current = (p.voltage - m.back_emf * w) * (1.0 / m.resistance);
  // Drag torque opposes the spin; w|w| keeps the sign right for an RK stage slightly below 0.
  p.accel = (m.torque_constant * p.current - v.drag_torque_coeff * w * std::abs(w)) *
            (1.0 / v.rotor_inertia);
  return p;
}

MotorPoint bldc(const Motor& m, const Vehicle& v, double w, double w_cmd) {
  const double kr = m.torque_constant / m.resistance;
  const double ff = m.speed_feedforward ? steady_state_voltage(m, v, w_cmd) : 0.0;
  const double u0 = ff + m.speed_kp * (w_cmd - w);  // voltage before the derivative term
  // Unsaturated: U = u0 - kd w_dot and J_r w_dot = kr (U - k_e w) - d w|w|, solved for w_dot
  // (the D term acts as extra inertia kr kd).
  const double drag = v.drag_torque_coeff * w * std::abs(w);
  const double w_dot =
      (kr * (u0 - m.back_emf * w) - drag) * (1.0 / (v.rotor_inertia + kr * m.speed_kd));
  const double U = u0 - m.speed_kd * w_dot;
  if (U >= 0.0 && U <= m.voltage_max) {
    return MotorPoint{U, (U - m.back_emf * w) * (1.0 / m.resistance), w_dot, false};
  }
  return motor_at_voltage(m, v, w, U);
}

MotorPoint ideal(const Motor& m, const Vehicle& v, double w) {
  return MotorPoint{steady_state_voltage(m, v, w),
                    v.drag_torque_coeff * w * w * (1.0 / m.torque_constant), 0.0, false};
}

void follow_command(const Motor& m, const RotorArray& cmd, StateVector& x) {
  if (m.model != MotorModel::ideal) return;
  for (int k = 0; k < kRotors; ++k) x[idx::rotor_speed + k] = std::max(cmd[k], 0.0);
}

}  // namespace quadmc::model
