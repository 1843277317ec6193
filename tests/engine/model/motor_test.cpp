// Rotor drives, MODEL.md section 4: steady states against the analytic roots, the speed-loop pole,
// and the quasi-steady current against a finely sub-stepped model with the L di/dt state.
#include "quadmc/model/motor.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include <gtest/gtest.h>

#include "quadmc/model/integrator.hpp"
#include "quadmc/model/rotors.hpp"
#include "support/reference_model.hpp"
#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

using test::tol;
using namespace test::tolerance;

// Integrate the quasi-steady bldc speed w under command w_cmd with RK4 at dt for T seconds.
double run_bldc(const Motor& m, const Vehicle& v, double w0, double w_cmd, double T, double dt) {
  using S = Eigen::Matrix<double, 1, 1>;
  S w{w0};
  const auto f = [&](double, const S& x) { return S{bldc(m, v, x[0], w_cmd).accel}; };
  const int n = static_cast<int>(std::lround(T / dt));
  for (int i = 0; i < n; ++i) w = rk4_step(f, i * dt, w, dt);
  return w[0];
}

TEST(Motor, SteadyStateSpeedIsTheRootOfTorqueBalance) {
  const Motor m;
  const Vehicle v;
  for (double U : {1.0, 4.0, 8.48, 12.0}) {
    const double w = steady_state_speed(m, v, U);
    // k_M (U - k_e w)/R = d w^2, relative to the drag torque.
    const double lhs = m.torque_constant * (U - m.back_emf * w) / m.resistance;
    EXPECT_NEAR(lhs, v.drag_torque_coeff * w * w, tol(kRoundOff) * v.drag_torque_coeff * w * w);
    // Open loop at constant U reaches it (time constant J_r R/(k_M k_e) ~ 40 ms; 2 s).
    using S = Eigen::Matrix<double, 1, 1>;
    S x{0.0};
    const auto f = [&](double, const S& s) {
      return S{reference::motor_at_voltage(m, v, s[0], U).accel};
    };
    for (int i = 0; i < 2000; ++i) x = rk4_step(f, i * 1e-3, x, 1e-3);
    EXPECT_NEAR(x[0], w, tol(kMotorSteadyState) * w) << "U = " << U;
    EXPECT_NEAR(steady_state_voltage(m, v, w), U, tol(kRoundOff) * U);
  }
}

TEST(Motor, SpeedLoopWithFeedforwardHasNoOffset) {
  const Motor m;
  const Vehicle v;
  const double wh = hover_speed(v);
  EXPECT_NEAR(run_bldc(m, v, 0.0, wh, 0.5, 1e-3), wh, tol(kMotorSteadyState) * wh);
  // At its steady state the hover command is an exact equilibrium.
  EXPECT_NEAR(bldc(m, v, wh, wh).accel, 0.0, tol(kMotorAccelRoundOff));
}

TEST(Motor, PurePdLeavesTheAnalyticOffset) {
  Motor m;
  m.speed_feedforward = false;
  const Vehicle v;
  const double wd = hover_speed(v);
  // Steady state of k_M (kp (w_d - w) - k_e w)/R = d w^2: the root of d w^2 + kr (kp + k_e) w -
  // kr kp w_d = 0 with kr = k_M/R.
  const double kr = m.torque_constant / m.resistance;
  const double b = kr * (m.speed_kp + m.back_emf), c = kr * m.speed_kp * wd;
  const double w_expect = 2 * c / (b + std::sqrt(b * b + 4 * v.drag_torque_coeff * c));
  const double w = run_bldc(m, v, 0.0, wd, 0.5, 1e-3);
  EXPECT_NEAR(w, w_expect, tol(kMotorSteadyState) * wd);
  EXPECT_LT(w, 0.95 * wd) << "a pure PD loop should leave an offset (why the feedforward exists)";
}

TEST(Motor, SaturatedLoopSettlesAtTheMaximumVoltageRoot) {
  const Motor m;
  const Vehicle v;
  const double w_max = steady_state_speed(m, v, m.voltage_max);
  // Saturated, the loop is open: pole -(k_M k_e/R + 2 d w)/J_r ~ -34 1/s, so integrate 2 s.
  const double w = run_bldc(m, v, 0.0, 2.0 * w_max, 2.0, 1e-3);
  EXPECT_NEAR(w, w_max, tol(kMotorSteadyState) * w_max);
  EXPECT_TRUE(bldc(m, v, w, 2.0 * w_max).saturated);
  EXPECT_DOUBLE_EQ(bldc(m, v, w, 2.0 * w_max).voltage, m.voltage_max);
  // Command below the current speed by a lot: voltage clips at 0 and the motor brakes.
  const MotorPoint brake = bldc(m, v, 250.0, 0.0);
  EXPECT_EQ(brake.voltage, 0.0);
  EXPECT_LT(brake.current, 0.0);
  EXPECT_LT(brake.accel, 0.0);
  // At rest with zero command nothing moves (w stays >= 0).
  EXPECT_EQ(bldc(m, v, 0.0, 0.0).accel, 0.0);
}

TEST(Motor, SpeedLoopPoleMatchesTheLinearisation) {
  const Vehicle v;
  for (double kd : {0.0, 1e-3}) {
    Motor m;
    m.speed_kd = kd;
    const double w = hover_speed(v), h = 1e-3;
    const double num = (bldc(m, v, w + h, w).accel - bldc(m, v, w - h, w).accel) / (2 * h);
    EXPECT_NEAR(num, speed_loop_pole(m, v, w), tol(kPoleDifference) * std::abs(num))
        << "kd = " << kd;
  }
  // Default gains: fast (|lambda| > 4 / control period) and inside RK4's real-axis stability
  // limit 2.78 with margin at dt = 1 ms.
  const Motor m;
  const double lambda = speed_loop_pole(m, v, hover_speed(v));
  EXPECT_LT(lambda, -400.0 * 0.9);
  EXPECT_LT(std::abs(lambda) * 1e-3, 0.5);
}

// Reference: the full electrical model U = R i + L di/dt + k_e w with the same speed loop
// (the D term uses w_dot from the current state), RK4 at a step << L/R.
struct FullMotor {
  double w, i;
};
FullMotor full_derivative(const Motor& m, const Vehicle& v, const FullMotor& s, double w_cmd) {
  const double w_dot =
      (m.torque_constant * s.i - v.drag_torque_coeff * s.w * std::abs(s.w)) / v.rotor_inertia;
  const double ff = m.speed_feedforward ? steady_state_voltage(m, v, w_cmd) : 0.0;
  const double U =
      std::clamp(ff + m.speed_kp * (w_cmd - s.w) - m.speed_kd * w_dot, 0.0, m.voltage_max);
  return {w_dot, (U - m.resistance * s.i - m.back_emf * s.w) / m.inductance};
}
std::vector<double> run_full(const Motor& m, const Vehicle& v, const std::vector<double>& cmds,
                             double hold, double h_ref, double sample_dt) {
  const double w0 = cmds.front();
  FullMotor s{w0, v.drag_torque_coeff * w0 * w0 / m.torque_constant};
  std::vector<double> out;
  const int per_sample = static_cast<int>(std::lround(sample_dt / h_ref));
  const int samples_per_hold = static_cast<int>(std::lround(hold / sample_dt));
  for (double c : cmds) {
    for (int j = 0; j < samples_per_hold; ++j) {
      for (int k = 0; k < per_sample; ++k) {
        const auto add = [](const FullMotor& a, const FullMotor& b, double h) {
          return FullMotor{a.w + h * b.w, a.i + h * b.i};
        };
        const FullMotor k1 = full_derivative(m, v, s, c);
        const FullMotor k2 = full_derivative(m, v, add(s, k1, h_ref / 2), c);
        const FullMotor k3 = full_derivative(m, v, add(s, k2, h_ref / 2), c);
        const FullMotor k4 = full_derivative(m, v, add(s, k3, h_ref), c);
        s.w += h_ref / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
        s.i += h_ref / 6 * (k1.i + 2 * k2.i + 2 * k3.i + k4.i);
      }
      out.push_back(s.w);
    }
  }
  return out;
}

TEST(Motor, QuasiSteadyCurrentAgreesWithSubSteppedInductiveModel) {
  const Motor m;
  const Vehicle v;
  const double wh = hover_speed(v);
  // Command steps held for 10 ms (the 100 Hz controller), including one into saturation.
  const std::vector<double> cmds{wh, wh + 20, wh - 30, wh + 5, 320.0, wh, wh - 10, wh};
  const double hold = 0.01, dt = 1e-3;
  const auto ref = run_full(m, v, cmds, hold, 1e-7, dt);
  const auto ref2 = run_full(m, v, cmds, hold, 2e-7, dt);  // the reference is converged
  double ref_conv = 0.0;
  for (size_t j = 0; j < ref.size(); ++j) ref_conv = std::max(ref_conv, std::abs(ref[j] - ref2[j]));
  EXPECT_LT(ref_conv, tol(kSubStepReference));

  // Engine: quasi-steady current, RK4 at dt = 1 ms.
  using S = Eigen::Matrix<double, 1, 1>;
  S w{cmds.front()};
  double peak = 0.0, settled = 0.0, max_step = 0.0, prev = cmds.front();
  size_t j = 0;
  for (double c : cmds) {
    max_step = std::max(max_step, std::abs(std::min(c, 290.0) - prev));
    prev = std::min(c, 290.0);
    const auto f = [&](double, const S& x) { return S{bldc(m, v, x[0], c).accel}; };
    for (int k = 0; k < 10; ++k, ++j) {
      w = rk4_step(f, 0.0, w, dt);
      const double e = std::abs(w[0] - ref[j]);
      peak = std::max(peak, e);
      if (k == 9) settled = std::max(settled, e);
    }
  }
  std::cout << "[ quasi-steady ] max |w - w_ref| = " << peak << " rad/s over command steps up to "
            << max_step << " rad/s (" << 100 * peak / max_step << " %); at the end of each hold "
            << settled << " rad/s; reference self-convergence " << ref_conv << " rad/s\n";
  EXPECT_LT(peak, tol(kQuasiSteadyPeak) * max_step);
  EXPECT_LT(settled, tol(kQuasiSteadySettled) * max_step);
}

TEST(Motor, IdealMotorsFollowTheCommandAndHold) {
  Motor m;
  m.model = MotorModel::ideal;
  const Vehicle v;
  StateVector x = initial_state();
  follow_command(m, {100.0, -5.0, 200.0, 300.0}, x);
  EXPECT_EQ(x[idx::rotor_speed + 0], 100.0);
  EXPECT_EQ(x[idx::rotor_speed + 1], 0.0);  // w >= 0
  EXPECT_EQ(x[idx::rotor_speed + 2], 200.0);
  EXPECT_EQ(x[idx::rotor_speed + 3], 300.0);
  const MotorPoint p = ideal(m, v, 200.0);
  EXPECT_EQ(p.accel, 0.0);
  // Reported current is the torque balance k_M i = d w^2, voltage the steady-state one.
  EXPECT_NEAR(m.torque_constant * p.current, v.drag_torque_coeff * 200.0 * 200.0, tol(kRoundOff));
  EXPECT_NEAR(p.voltage, steady_state_voltage(m, v, 200.0), tol(kRoundOff));
  // bldc: follow_command leaves the state alone.
  Motor b;
  StateVector y = initial_state();
  follow_command(b, {100.0, 100.0, 100.0, 100.0}, y);
  EXPECT_EQ(y, initial_state());
}

}  // namespace
}  // namespace quadmc::model
