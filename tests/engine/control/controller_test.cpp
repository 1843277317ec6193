// The discrete cascade PDD2 update: channel signs against MODEL.md's torques and hover kinematics,
// backward differences at the control rate, no derivative kick, limits, tilt compensation.
#include "quadmc/control/controller.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "support/reference_model.hpp"
#include "support/tolerance.hpp"

namespace quadmc::control {
namespace {

using test::tol;
namespace tl = test::tolerance;

Gains default_gains() {
  return resolve_gains(Controller{}, Vehicle{});
}

// A measurement hovering level at altitude y with inertial velocity v.
Measurement at(double y, const Eigen::Vector3d& v = Eigen::Vector3d::Zero(), double psi = 0.0) {
  Measurement m;
  m.position = {0.0, y, 0.0};
  m.velocity_inertial = v;
  m.euler = {0.0, 0.0, psi};
  return m;
}

Reference manoeuvre(const Eigen::Vector3d& vd, double yaw = 0.0) {
  Reference r;
  r.hold_altitude = false;
  r.velocity = vd;
  r.yaw = yaw;
  r.segment = 1;
  return r;
}

TEST(Controller, HoverEquilibriumCommandsTheHoverSpeed) {
  const Gains g = default_gains();
  Reference r;  // hold 1 m
  ControllerState s;
  for (int k = 0; k < 3; ++k) {
    const Update u = update(g, s, at(1.0), r, k * g.period);
    for (double w : u.rotor_speed_cmd) EXPECT_NEAR(w, g.hover_speed, tol(tl::kRoundOff) * 300);
    s = u.state;
  }
}

// In hover, x_ddot = -g theta and z_ddot = +g gamma (MODEL.md). A channel's sign is right when
// the torque it makes (MODEL.md's U2, U3, U4 from the commanded speeds) turns the vehicle towards
// the angle that accelerates along the velocity error.
TEST(Controller, PositiveXErrorPitchesToAccelerateAlongX) {
  const Gains g = default_gains();
  const Update u = update(g, {}, at(1.0), manoeuvre({0.3, 0.0, 0.0}), 0.0);
  EXPECT_GT(u.channels.dw_x, 0.0);
  const Eigen::Vector3d M = reference::rotor_torque(Vehicle{}, u.rotor_speed_cmd);
  EXPECT_LT(M.z(), 0.0);  // Omega_z' < 0 -> theta < 0 -> x_ddot = -g theta > 0
  EXPECT_NEAR(M.x(), 0.0, tol(tl::kRoundOff));
  // Only the second-order yaw coupling of a linear mixer remains: w1^2 + w3^2 grows by 2 dw^2.
  const double dw = u.channels.dw_x;
  EXPECT_NEAR(M.y(), -2.0 * Vehicle{}.drag_torque_coeff * dw * dw, tol(tl::kRoundOff));
}

TEST(Controller, PositiveZErrorRollsToAccelerateAlongZ) {
  const Gains g = default_gains();
  const Update u = update(g, {}, at(1.0), manoeuvre({0.0, 0.0, 0.3}), 0.0);
  EXPECT_GT(u.channels.dw_z, 0.0);
  const Eigen::Vector3d M = reference::rotor_torque(Vehicle{}, u.rotor_speed_cmd);
  EXPECT_GT(M.x(), 0.0);  // Omega_x' > 0 -> gamma > 0 -> z_ddot = +g gamma > 0
  EXPECT_NEAR(M.z(), 0.0, tol(tl::kRoundOff));
  const double dw = u.channels.dw_z;  // w2^2 + w4^2 grows by 2 dw^2
  EXPECT_NEAR(M.y(), 2.0 * Vehicle{}.drag_torque_coeff * dw * dw, tol(tl::kRoundOff));
}

TEST(Controller, PositiveYErrorRaisesThrust) {
  const Gains g = default_gains();
  const Update up = update(g, {}, at(1.0), manoeuvre({0.0, 0.4, 0.0}), 0.0);
  const Update down = update(g, {}, at(1.0), manoeuvre({0.0, -0.4, 0.0}), 0.0);
  const Vehicle v;
  EXPECT_GT(reference::total_thrust(v, up.rotor_speed_cmd), v.mass * v.gravity);
  EXPECT_LT(reference::total_thrust(v, down.rotor_speed_cmd), v.mass * v.gravity);
  // Below the desired altitude in hover: climb.
  const Update low = update(g, {}, at(0.5), Reference{}, 0.0);
  EXPECT_GT(low.channels.climb_rate_cmd, 0.0);
  EXPECT_GT(reference::total_thrust(v, low.rotor_speed_cmd), v.mass * v.gravity);
}

TEST(Controller, PositiveYawErrorTurnsTowardsPositiveYaw) {
  const Gains g = default_gains();
  const Update u = update(g, {}, at(1.0), manoeuvre(Eigen::Vector3d::Zero(), 0.1), 0.0);
  EXPECT_GT(u.channels.dw_yaw, 0.0);
  const Eigen::Vector3d M = reference::rotor_torque(Vehicle{}, u.rotor_speed_cmd);
  EXPECT_GT(M.y(), 0.0);  // U4 > 0 -> psi_ddot > 0
  EXPECT_NEAR(M.x(), 0.0, tol(tl::kRoundOff));
  EXPECT_NEAR(M.z(), 0.0, tol(tl::kRoundOff));
  // Wrapping: a target just across +-pi is reached the short way.
  const Update w = update(g, {}, at(1.0, Eigen::Vector3d::Zero(), 3.1),
                          manoeuvre(Eigen::Vector3d::Zero(), -3.1), 0.0);
  EXPECT_GT(w.channels.dw_yaw, 0.0);
}

// Yawed by +90 degrees the body X axis points along inertial -Z (R_y(pi/2) e_x = [0, 0, -1]) and
// body Z along inertial +X: an inertial +x error must be handled by the roll pair.
TEST(Controller, HorizontalErrorsAreRotatedIntoTheHeadingFrame) {
  const Gains g = default_gains();
  const double psi = std::numbers::pi / 2;
  const Update u =
      update(g, {}, at(1.0, Eigen::Vector3d::Zero(), psi), manoeuvre({0.3, 0.0, 0.0}, psi), 0.0);
  EXPECT_NEAR(u.channels.dw_x, 0.0, tol(tl::kRoundOff) * 100);
  EXPECT_GT(u.channels.dw_z, 0.0);
}

// e(t) quadratic in t: the backward differences at the control rate are exact for e' at the
// midpoint convention (e_n - e_{n-1})/T and for e'' = 2 a.
TEST(Controller, BackwardDifferencesAtTheControlRate) {
  Gains g = default_gains();
  g.derivative = DerivativeKind::raw;
  g.velocity_x = {0.0, 0.0, 1.0};  // dw_x = e_ddot only
  g.max_differential = 1e9;
  const double T = g.period, a = 3.0, b = -0.7;
  auto vx = [&](double t) { return -(a * t * t + b * t); };  // e = V_d - V = a t^2 + b t
  ControllerState s;
  for (int n = 0; n < 5; ++n) {
    const double t = 2.0 + n * T;
    const Update u =
        update(g, s, at(1.0, {vx(t), 0.0, 0.0}), manoeuvre(Eigen::Vector3d::Zero()), t);
    const double e = a * t * t + b * t;
    EXPECT_NEAR(u.channels.error.x(), e, tol(tl::kRoundOff) * 100);
    if (n == 0) {
      EXPECT_EQ(u.channels.error_dot.x(), 0.0);  // no history yet: no derivative term
      EXPECT_EQ(u.channels.error_ddot.x(), 0.0);
    } else {
      const double tp = t - T;
      const double e_prev = a * tp * tp + b * tp;
      EXPECT_NEAR(u.channels.error_dot.x(), (e - e_prev) / T, tol(tl::kSecondDifference));
      if (n == 1) {
        EXPECT_EQ(u.channels.error_ddot.x(), 0.0);  // needs two past samples
      } else {
        // Divided differences of a quadratic: exact up to round-off amplified by 1/T^2.
        EXPECT_NEAR(u.channels.error_ddot.x(), 2.0 * a, tol(tl::kSecondDifference));
        EXPECT_NEAR(u.channels.dw_x, 2.0 * a, tol(tl::kSecondDifference));
      }
    }
    s = u.state;
  }
  EXPECT_EQ(s.updates, 5);
}

// A step of the reference (hover -> manoeuvre) with the vehicle at rest changes the P term only,
// whichever derivative estimate is used.
class SegmentSwitch : public ::testing::TestWithParam<DerivativeKind> {};

TEST_P(SegmentSwitch, DoesNotKickTheDerivatives) {
  Gains g = default_gains();
  g.derivative = GetParam();
  ControllerState s;
  Reference hover;
  hover.altitude = 1.0;
  for (int n = 0; n < 3; ++n) s = update(g, s, at(1.0), hover, n * g.period).state;
  const Update u = update(g, s, at(1.0), manoeuvre({-0.5, 0.5, 0.3}), 3 * g.period);
  EXPECT_NEAR(u.channels.error.x(), -0.5, tol(tl::kRoundOff));
  EXPECT_EQ(u.channels.error_dot.norm(), 0.0);
  EXPECT_EQ(u.channels.error_ddot.norm(), 0.0);
  ASSERT_LT(std::abs(g.velocity_x.kp * 0.5), g.max_differential);  // unsaturated
  EXPECT_NEAR(u.channels.dw_x, g.velocity_x.kp * -0.5, tol(tl::kRoundOff) * 100);
  // The next update, same segment, reference still constant: derivatives stay zero (the filter
  // at rest to round-off: phi x + g0 x equals x to a few ulps, times wf^2 in e'').
  const Update u2 = update(g, u.state, at(1.0), manoeuvre({-0.5, 0.5, 0.3}), 4 * g.period);
  EXPECT_NEAR(u2.channels.error_ddot.norm(), 0.0, tol(tl::kFilteredDerivative));
  // Within a segment a reference change does enter the derivative (derivative on the error).
  const Update u3 = update(g, u2.state, at(1.0), manoeuvre({-0.4, 0.5, 0.3}), 5 * g.period);
  if (g.derivative == DerivativeKind::raw) {
    EXPECT_NEAR(u3.channels.error_dot.x(), 0.1 / g.period, tol(tl::kSecondDifference));
  } else {
    // The filter's response to the 0.1 m/s change, ramped in over one period (first-order
    // hold): positive, and below the raw difference it smooths.
    EXPECT_GT(u3.channels.error_dot.x(), 0.0);
    EXPECT_LT(u3.channels.error_dot.x(), 0.1 / g.period);
    EXPECT_GT(u3.channels.error_ddot.x(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Derivatives, SegmentSwitch,
                         ::testing::Values(DerivativeKind::raw, DerivativeKind::filtered));

// The filtered estimate keeps the sign conventions: a vehicle accelerating along +x (measured
// velocity rising at a constant rate) has e' < 0 and a positive-x error still pitches forward.
TEST(Controller, FilteredDerivativeSignsFollowTheMotion) {
  const Gains g = default_gains();
  ASSERT_EQ(g.derivative, DerivativeKind::filtered);  // the default
  ControllerState s;
  const double a = 0.5;  // m/s^2
  Update u;
  for (int n = 0; n < 200; ++n) {
    const double t = n * g.period;
    u = update(g, s, at(1.0, {a * t, 0.0, 0.0}), manoeuvre(Eigen::Vector3d::Zero()), t);
    s = u.state;
  }
  // After 2 s (100 filter time constants) the filtered e' of a ramp is exactly -a, e'' zero.
  EXPECT_NEAR(u.channels.error_dot.x(), -a, tol(tl::kFilteredDerivative));
  EXPECT_NEAR(u.channels.error_ddot.x(), 0.0, tol(tl::kFilteredDerivative));
  EXPECT_LT(u.channels.dw_x, 0.0);  // moving +x faster than desired: pitch back
}

TEST(Controller, SaturationsHold) {
  const Gains g = default_gains();
  // Huge errors: differentials at their limit, every command within [0, max_rotor_speed].
  const Update u = update(g, {}, at(1.0), manoeuvre({50.0, 50.0, -50.0}, 1.0), 0.0);
  EXPECT_EQ(u.channels.dw_x, g.max_differential);
  EXPECT_EQ(u.channels.dw_z, -g.max_differential);
  EXPECT_EQ(u.channels.dw_yaw, g.max_differential);
  EXPECT_EQ(u.channels.collective, g.max_rotor_speed);
  for (double w : u.rotor_speed_cmd) {
    EXPECT_GE(w, 0.0);
    EXPECT_LE(w, g.max_rotor_speed);
  }
  EXPECT_EQ(u.rotor_speed_cmd[2], g.max_rotor_speed - 2 * g.max_differential);
  // Falling demand: collective floors at 0, no negative rotor speed.
  const Update d = update(g, {}, at(1.0), manoeuvre({0.0, -80.0, 0.0}), 0.0);
  EXPECT_EQ(d.channels.collective, 0.0);
  for (double w : d.rotor_speed_cmd) EXPECT_GE(w, 0.0);
  // The altitude loop's output is limited to the admissible climb rate.
  const Update c = update(g, {}, at(-100.0), Reference{}, 0.0);
  EXPECT_EQ(c.channels.climb_rate_cmd, g.max_climb_rate);
  const Update c2 = update(g, {}, at(100.0), Reference{}, 0.0);
  EXPECT_EQ(c2.channels.climb_rate_cmd, -g.max_climb_rate);
}

TEST(Controller, TiltCompensationKeepsTheVerticalThrust) {
  Gains g = default_gains();
  Measurement m = at(1.0);
  m.euler = {0.2, -0.3, 0.0};
  const double up = std::cos(0.2) * std::cos(-0.3);
  const Update u = update(g, {}, m, Reference{}, 0.0);
  // Vertical thrust component b sum w^2 cos(theta) cos(gamma) = m g, as level.
  const Vehicle v;
  double sum = 0.0;
  for (double w : u.rotor_speed_cmd) sum += w * w;
  EXPECT_NEAR(v.thrust_coeff * sum * up, v.mass * v.gravity,
              tol(tl::kRoundOff) * 10);  // level errors: no differentials
  EXPECT_NEAR(u.channels.collective, g.hover_speed / std::sqrt(up), tol(tl::kRoundOff) * 300);
  g.tilt_compensation = false;
  EXPECT_NEAR(update(g, {}, m, Reference{}, 0.0).channels.collective, g.hover_speed,
              tol(tl::kRoundOff) * 300);
  // Beyond the cosine floor the compensation stops growing.
  g.tilt_compensation = true;
  m.euler = {1.4, 0.0, 0.0};
  EXPECT_NEAR(update(g, {}, m, Reference{}, 0.0).channels.collective,
              g.hover_speed / std::sqrt(kMinTiltCosine), tol(tl::kRoundOff) * 300);
}

}  // namespace
}  // namespace quadmc::control
