#pragma once
// Rotor drives, MODEL.md section 4 (eq 14-15): U = R i + L di/dt + k_e w, J_r w_dot = k_M i - d
// w^2, voltage saturated to [0, U_max], w >= 0, with a per-motor PD speed loop
//   U = U_ff(w_d) + kp (w_d - w) + kd d/dt(w_d - w),   U_ff(w) = k_e w + R d w^2 / k_M  (ours).
// The feedforward is the steady-state voltage for w_d: a pure PD leaves a speed offset that the
// altitude PD cannot remove. The derivative acts on the measured speed only (w_d is held between
// control updates, so d/dt(w_d - w) = -w_dot; its jumps are not differentiated).
//
// Electrical handling: L/R = 25 us << dt = 1 ms, so the current is quasi-steady,
// i = (U - k_e w)/R. The neglected lag delays the torque by L/R after each voltage jump; the
// speed error this causes is bounded by about |lambda| (L/R) |dw_d| (lambda: the speed-loop pole),
// about 1 % of a command step with the default gains, and decays with the loop (docs/model.md;
// measured against a sub-stepped L di/dt reference in tests/engine/model/motor_test.cpp).
//
// `ideal` motors: w = w_d with no lag. The state's rotor slots are set by follow_command() at each
// control update and derivative() holds them (w_dot = 0) until the next one.

#include "quadmc/config/params.hpp"
#include "quadmc/model/state.hpp"

namespace quadmc::model {

struct MotorPoint {
  double voltage = 0.0;    // V, after saturation
  double current = 0.0;    // A (quasi-steady)
  double accel = 0.0;      // dw/dt [rad/s^2]
  bool saturated = false;  // the PD voltage was clipped to [0, U_max]
};

// Steady-state voltage that holds speed w: k_e w + R d w^2 / k_M [V].
double steady_state_voltage(const Motor& m, const Vehicle& v, double w);

// Steady-state speed at constant voltage U: the positive root of k_M (U - k_e w)/R = d w^2.
double steady_state_speed(const Motor& m, const Vehicle& v, double U);

// Linearised pole of the bldc speed loop at speed w [1/s, negative]:
// -(k_M (k_e + kp)/R + 2 d w) / (J_r + k_M kd / R). The feedforward depends on w_d only, so it
// does not move the pole.
double speed_loop_pole(const Motor& m, const Vehicle& v, double w);

// m.model's law at speed w and held command w_cmd (the kernel's, at width 1).
MotorPoint motor_point(const Motor& m, const Vehicle& v, double w, double w_cmd);

// bldc with its speed loop: speed w, held command w_cmd.
MotorPoint bldc(const Motor& m, const Vehicle& v, double w, double w_cmd);

// `ideal` motor holding speed w: w_dot = 0, voltage U_ff(w), current d w^2 / k_M.
MotorPoint ideal(const Motor& m, const Vehicle& v, double w);

// For `ideal` motors, set the state's rotor speeds to max(w_cmd, 0); no-op for `bldc`.
// The flight loop calls this at every control update, right after the new command is held.
void follow_command(const Motor& m, const RotorArray& cmd, StateVector& x);

}  // namespace quadmc::model
