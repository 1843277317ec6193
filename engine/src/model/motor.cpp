#include "quadmc/model/motor.hpp"

#include "lanes/consts.hpp"
#include "lanes/scalar.hpp"

#include <algorithm>
#include <cmath>

// The motor laws themselves are the kernel's (lanes/rhs.inl, motor); these are their width-1
// entries and the steady-state relations the controller and the checks use.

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

MotorPoint motor_point(const Motor& m, const Vehicle& v, double w, double w_cmd) {
  lanes::Consts k{};
  lanes::set_motor_lane(k, 0, m, v);
  MotorPoint p;
  double saturated = 0.0;
  lanes::scalar_kernel().motors(k, {&w, &w_cmd, &p.voltage, &p.current, &p.accel, &saturated});
  p.saturated = saturated != 0.0;
  return p;
}

MotorPoint bldc(const Motor& m, const Vehicle& v, double w, double w_cmd) {
  Motor bldc_motor = m;
  bldc_motor.model = MotorModel::bldc;
  return motor_point(bldc_motor, v, w, w_cmd);
}

MotorPoint ideal(const Motor& m, const Vehicle& v, double w) {
  Motor ideal_motor = m;
  ideal_motor.model = MotorModel::ideal;
  return motor_point(ideal_motor, v, w, w);
}

void follow_command(const Motor& m, const RotorArray& cmd, StateVector& x) {
  if (m.model != MotorModel::ideal) return;
  for (int k = 0; k < kRotors; ++k) x[idx::rotor_speed + k] = std::max(cmd[k], 0.0);
}

}  // namespace quadmc::model
