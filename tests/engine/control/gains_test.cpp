// Pole placement: the closed loop of the linearised simplified model, built from physical states
// (velocity, angle, body rate) rather than from the characteristic polynomial the derivation uses,
// has exactly the requested eigenvalues.
#include "quadmc/control/gains.hpp"

#include <algorithm>
#include <complex>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "support/tolerance.hpp"

namespace quadmc::control {
namespace {

std::vector<double> sorted_real_eigenvalues(const Eigen::MatrixXd& A) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  std::vector<double> re;
  for (int i = 0; i < A.rows(); ++i) {
    const std::complex<double> l = es.eigenvalues()[i];
    EXPECT_NEAR(l.imag(), 0.0, test::tol(test::tolerance::kPolePlacement));
    re.push_back(l.real());
  }
  std::sort(re.begin(), re.end());
  return re;
}

template <std::size_t N>
void expect_poles(const Eigen::MatrixXd& A, std::array<double, N> poles) {
  std::sort(poles.begin(), poles.end());
  const auto got = sorted_real_eigenvalues(A);
  ASSERT_EQ(got.size(), N);
  for (std::size_t i = 0; i < N; ++i) {
    EXPECT_NEAR(got[i], poles[i], test::tol(test::tolerance::kPolePlacement) * std::abs(poles[i]))
        << "pole " << i;
  }
}

Vehicle test_vehicle() {
  Vehicle v;
  v.inertia = {0.07, 0.11, 0.13};  // distinct inertias: a swapped axis changes the poles
  return v;
}

TEST(Gains, MonicFromRoots) {
  const auto a = monic_from_roots(std::array<double, 3>{-2.0, -3.0, -4.0});
  EXPECT_DOUBLE_EQ(a[0], 24.0);
  EXPECT_DOUBLE_EQ(a[1], 26.0);
  EXPECT_DOUBLE_EQ(a[2], 9.0);
}

// Pitch channel: states (V_x, theta, Omega_z); V_x' = -g theta, theta' = Omega_z,
// Omega_z' = U3/Izz with U3 = b l (w3^2 - w1^2) ~ -4 b l w_h dw_x (mixer),
// dw_x = Kp e + Kd e' + Kdd e'' with e = -V_x, e' = g theta, e'' = g Omega_z.
TEST(Gains, HorizontalClosedLoopHasTheRequestedPoles) {
  Controller c;
  c.horizontal_poles = {-1.5, -3.5, -6.0};
  const Vehicle v = test_vehicle();
  const Gains k = derive_gains(c, v);
  const double g = v.gravity, b = v.thrust_coeff, l = v.arm_length, wh = k.hover_speed;
  for (const bool pitch : {true, false}) {
    const PDD2Gains& p = pitch ? k.velocity_x : k.velocity_z;
    // Roll: V_z' = +g gamma, gamma' = Omega_x, Omega_x' = U2/Ixx, U2 ~ +4 b l w_h dw_z,
    // e' = -g gamma, e'' = -g Omega_x.
    const double s = pitch ? -1.0 : 1.0;  // sign of the angle in V' and of dw in the torque
    const double I = pitch ? v.inertia.Izz : v.inertia.Ixx;
    const double torque_per_dw = s * 4.0 * b * l * wh / I;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
    A(0, 1) = s * g;
    A(1, 2) = 1.0;
    // dw = Kp (-V) + Kd (-s g angle) + Kdd (-s g rate)
    A(2, 0) = torque_per_dw * (-p.kp);
    A(2, 1) = torque_per_dw * (-p.kd * s * g);
    A(2, 2) = torque_per_dw * (-p.kdd * s * g);
    SCOPED_TRACE(pitch ? "pitch (x)" : "roll (z)");
    expect_poles(A, c.horizontal_poles);
  }
}

// Hover cascade: states (y, V_y); y' = V_y, V_y' = k_y dw,
// dw = Kp_v (V_yd - V_y), V_yd = Kp_a (y_d - y) + Kd_a (-V_y).
TEST(Gains, AltitudeCascadeHasTheRequestedPoles) {
  Controller c;
  c.vertical_pole = -6.0;
  c.altitude_poles = {-2.5, -3.0};
  const Vehicle v = test_vehicle();
  const Gains k = derive_gains(c, v);
  const double ky = 8.0 * v.thrust_coeff * k.hover_speed / v.mass;
  Eigen::MatrixXd A(2, 2);
  A << 0.0, 1.0, -ky * k.velocity_y.kp * k.altitude.kp,
      -ky * k.velocity_y.kp * (1.0 + k.altitude.kd);
  expect_poles(A, c.altitude_poles);
  // The vertical velocity loop alone: V_y' = -k_y Kp V_y.
  EXPECT_NEAR(-ky * k.velocity_y.kp, c.vertical_pole,
              test::tol(test::tolerance::kPolePlacement) * 6.0);
  EXPECT_EQ(k.velocity_y.kd, 0.0);
  EXPECT_EQ(k.velocity_y.kdd, 0.0);
}

// Yaw: states (psi, Omega_y); psi' = Omega_y, Omega_y' = U4/Iyy, U4 ~ 8 d w_h dw_yaw,
// dw_yaw = Kp (psi_d - psi) + Kd (-Omega_y).
TEST(Gains, YawClosedLoopHasTheRequestedPoles) {
  Controller c;
  c.yaw_poles = {-1.0, -4.0};
  const Vehicle v = test_vehicle();
  const Gains k = derive_gains(c, v);
  const double kyaw = 8.0 * v.drag_torque_coeff * k.hover_speed / v.inertia.Iyy;
  Eigen::MatrixXd A(2, 2);
  A << 0.0, 1.0, -kyaw * k.yaw.kp, -kyaw * k.yaw.kd;
  expect_poles(A, c.yaw_poles);
}

TEST(Gains, DefaultsAreStableAndPositive) {
  const Gains k = derive_gains(Controller{}, Vehicle{});
  for (const PDD2Gains* p : {&k.velocity_x, &k.velocity_z}) {
    EXPECT_GT(p->kp, 0.0);
    EXPECT_GT(p->kd, 0.0);
    EXPECT_GT(p->kdd, 0.0);
  }
  EXPECT_GT(k.velocity_y.kp, 0.0);
  EXPECT_GT(k.altitude.kp, 0.0);
  EXPECT_GE(k.altitude.kd, 0.0);
  EXPECT_GT(k.yaw.kp, 0.0);
  EXPECT_GT(k.yaw.kd, 0.0);
  EXPECT_DOUBLE_EQ(k.period, 1.0 / Controller{}.rate_hz);
}

TEST(Gains, ResolveUsesGivenGainsWhenNotDeriving) {
  Controller c;
  c.derive_gains = false;
  c.velocity_x = {1.0, 2.0, 3.0};
  c.altitude = {0.5, 0.25, 0.0};
  c.rate_hz = 250.0;
  const Gains k = resolve_gains(c, Vehicle{});
  EXPECT_EQ(k.velocity_x.kp, 1.0);
  EXPECT_EQ(k.velocity_x.kd, 2.0);
  EXPECT_EQ(k.velocity_x.kdd, 3.0);
  EXPECT_EQ(k.altitude.kp, 0.5);
  EXPECT_EQ(k.period, 1.0 / 250.0);
  c.derive_gains = true;
  EXPECT_NE(resolve_gains(c, Vehicle{}).velocity_x.kp, 1.0);
}

TEST(Gains, RejectsUnstableOrInvalidPoles) {
  Controller c;
  c.horizontal_poles[1] = 0.5;
  EXPECT_THROW(derive_gains(c, Vehicle{}), std::invalid_argument);
  c = Controller{};
  c.vertical_pole = 0.0;
  EXPECT_THROW(derive_gains(c, Vehicle{}), std::invalid_argument);
  c = Controller{};
  c.yaw_poles[0] = std::nan("");
  EXPECT_THROW(derive_gains(c, Vehicle{}), std::invalid_argument);
  c = Controller{};
  c.rate_hz = 0.0;
  EXPECT_THROW(resolve_gains(c, Vehicle{}), std::invalid_argument);
  try {
    c = Controller{};
    c.altitude_poles[1] = 2.0;
    derive_gains(c, Vehicle{});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("altitude_poles[1]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quadmc::control
