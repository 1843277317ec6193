// The right-hand side, MODEL.md section 3: analytic motions, invariants, one sign test per factor,
// an independent inertial-frame formulation, and RK4's order on the full model against DOPRI5.
#include "quadmc/model/dynamics.hpp"

#include <cmath>
#include <iostream>
#include <numbers>
#include <type_traits>

#include <gtest/gtest.h>

#include "quadmc/model/integrator.hpp"
#include "quadmc/model/motor.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/rotors.hpp"
#include "quadmc/model/step.hpp"
#include "quadmc/model/wind.hpp"
#include "quadmc/random/stream.hpp"
#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

using test::tol;
using namespace test::tolerance;
constexpr double pi = std::numbers::pi;

Factors all_factors() {
  return Factors{true, true, true, true, true};
}

FlightConfig ideal_config() {
  FlightConfig c;
  c.motor.model = MotorModel::ideal;
  return c;
}

StateVector state_at(const Eigen::Vector3d& pos, const Eigen::Vector3d& euler,
                     const Eigen::Vector3d& V, const Eigen::Vector3d& Om, const RotorArray& w) {
  StateVector x = StateVector::Zero();
  x.segment<3>(idx::position) = pos;
  x.segment<3>(idx::velocity) = V;
  const Eigen::Quaterniond q = quaternion_from_euler(euler);
  x.segment<4>(idx::attitude) << q.w(), q.x(), q.y(), q.z();
  x.segment<3>(idx::omega) = Om;
  for (int k = 0; k < kRotors; ++k) x[idx::rotor_speed + k] = w[k];
  return x;
}

// Fly with held inputs for n steps of dt from t0 (model::step: RK4 + renormalisation).
StateVector fly_held(const FlightConfig& c, const Factors& f, StateVector x, const Inputs& u,
                     double t0, double dt, long n) {
  for (long i = 0; i < n; ++i) x = step(c, f, t0 + i * dt, x, u, dt);
  return x;
}

TEST(Dynamics, FreeFallWithRotorsStoppedIsExact) {
  // RK4 integrates the quadratic y(t) exactly; with rotors stopped every factor but drag and
  // wind is zero (no rotation, Wr = 0), so C, G, R on change nothing.
  for (const Factors f : {Factors{}, Factors{true, true, false, false, true}}) {
    for (MotorModel mm : {MotorModel::bldc, MotorModel::ideal}) {
      FlightConfig c;
      c.motor.model = mm;
      const StateVector x0 = state_at({1, 50, -2}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0, 0});
      const double T = 2.0;
      const StateVector x = fly_held(c, f, x0, Inputs{}, 0.0, 1e-3, 2000);
      EXPECT_NEAR(x[idx::position + 1], 50 - 0.5 * 9.81 * T * T, tol(kAccumulatedRoundOff));
      EXPECT_NEAR(x[idx::velocity + 1], -9.81 * T, tol(kAccumulatedRoundOff));
      EXPECT_EQ(x[idx::position + 0], 1.0);
      EXPECT_EQ(x[idx::position + 2], -2.0);
    }
  }
}

TEST(Dynamics, HoverAtTheHoverSpeedStaysPut) {
  // Every factor but wind on; ideal motors, and bldc at its own steady state.
  const Factors f{true, true, true, false, true};
  for (MotorModel mm : {MotorModel::ideal, MotorModel::bldc}) {
    FlightConfig c;
    c.motor.model = mm;
    const double wh = hover_speed(c.vehicle);
    Inputs u;
    u.rotor_speed_cmd = {wh, wh, wh, wh};
    const StateVector x0 = state_at({0, 1, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {wh, wh, wh, wh});
    const StateVector x = fly_held(c, f, x0, u, 0.0, 1e-3, 10000);  // 10 s
    EXPECT_LT((x - x0).norm(), tol(kAccumulatedRoundOff)) << "motor " << static_cast<int>(mm);
  }
}

struct RigidBody {
  FlightConfig cfg;
  Factors f{false, true, false, false, false};  // centripetal only
  RigidBody() {
    cfg.vehicle.inertia = {0.05, 0.10, 0.15};  // Iyy intermediate
  }
  Eigen::Vector3d I() const {
    return {cfg.vehicle.inertia.Ixx, cfg.vehicle.inertia.Iyy, cfg.vehicle.inertia.Izz};
  }
};

TEST(Dynamics, TorqueFreeBodyConservesEnergyAndAngularMomentum) {
  const RigidBody b;
  const StateVector x0 = state_at({0, 100, 0}, {0.1, 0.2, 0.3}, {0, 0, 0}, {1, 2, 3}, {0, 0, 0, 0});
  const auto energy = [&](const StateVector& x) {
    return 0.5 * b.I().dot(omega_body(x).cwiseAbs2());
  };
  const auto L_inertial = [&](const StateVector& x) {
    return Eigen::Vector3d(rotation_of(x) * b.I().cwiseProduct(omega_body(x)));
  };
  const double E0 = energy(x0);
  const Eigen::Vector3d L0 = L_inertial(x0);
  StateVector x = x0;
  double dE = 0.0, dL = 0.0, dLvec = 0.0;
  for (int i = 0; i < 20000; ++i) {  // 20 s at dt = 1 ms
    x = step(b.cfg, b.f, i * 1e-3, x, Inputs{}, 1e-3);
    dE = std::max(dE, std::abs(energy(x) - E0) / E0);
    dL = std::max(dL, std::abs(L_inertial(x).norm() - L0.norm()) / L0.norm());
    dLvec = std::max(dLvec, (L_inertial(x) - L0).norm() / L0.norm());
  }
  std::cout << "[ rigid body ] RK4 dt=1ms, 20 s: max relative drift of energy " << dE << ", of |L| "
            << dL << ", of the inertial vector L " << dLvec << "\n";
  EXPECT_LT(dE, tol(kRigidBodyInvariantDrift));
  EXPECT_LT(dL, tol(kRigidBodyInvariantDrift));
  EXPECT_LT(dLvec, tol(kRigidBodyInvariantDrift));
}

TEST(Dynamics, IntermediateAxisIsUnstableMajorAndMinorAreStable) {
  const RigidBody b;
  const Eigen::Vector3d I = b.I();
  const double W = 5.0, eps = 1e-6;
  // Linearised growth rate about the intermediate axis: W sqrt((Iyy-Ixx)(Izz-Iyy)/(Ixx Izz)).
  const double lambda = W * std::sqrt((I[1] - I[0]) * (I[2] - I[1]) / (I[0] * I[2]));
  StateVector x = state_at({0, 100, 0}, {0, 0, 0}, {0, 0, 0}, {eps, W, eps}, {0, 0, 0, 0});
  const auto run_to = [&](StateVector s, double t0, double t1) {
    return fly_held(b.cfg, b.f, s, Inputs{}, t0, 1e-3, std::lround((t1 - t0) / 1e-3));
  };
  const StateVector x1 = run_to(x, 0.0, 1.5);
  const StateVector x2 = run_to(x1, 1.5, 3.0);
  const double rate = std::log(std::abs(x2[idx::omega]) / std::abs(x1[idx::omega])) / 1.5;
  std::cout << "[ rigid body ] intermediate-axis growth rate " << rate << " 1/s, linear theory "
            << lambda << "\n";
  EXPECT_NEAR(rate, lambda, tol(kGrowthRate) * lambda);
  // Left alone it flips: the spin about Y reverses within 10 s.
  double min_Oy = W;
  StateVector s = x2;
  for (int i = 0; i < 7000; ++i) {
    s = step(b.cfg, b.f, 3.0 + i * 1e-3, s, Inputs{}, 1e-3);
    min_Oy = std::min(min_Oy, s[idx::omega + 1]);
  }
  EXPECT_LT(min_Oy, -0.9 * W);
  // About the major (Z) and minor (X) axes the perturbation stays of its initial size.
  for (int axis : {0, 2}) {
    Eigen::Vector3d Om = Eigen::Vector3d::Constant(1e-3);
    Om[axis] = W;
    StateVector y = state_at({0, 100, 0}, {0, 0, 0}, {0, 0, 0}, Om, {0, 0, 0, 0});
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
      y = step(b.cfg, b.f, i * 1e-3, y, Inputs{}, 1e-3);
      Eigen::Vector3d p = omega_body(y);
      p[axis] = 0.0;
      worst = std::max(worst, p.norm());
    }
    EXPECT_LT(worst, 10 * std::sqrt(2.0) * 1e-3) << "axis " << axis;
  }
}

TEST(Dynamics, GyroscopicMomentSignSizeAndPrecession) {
  FlightConfig c = ideal_config();
  const Factors f{true, false, false, false, false};  // gyro only
  const RotorArray w{300, 100, 300, 100};             // Wr = 400 rad/s along +Y
  const double Wr = 400.0, Jr = c.vehicle.rotor_inertia;
  const double Ixx = c.vehicle.inertia.Ixx, Izz = c.vehicle.inertia.Izz;
  const double Ox = 0.5;
  const StateVector x0 = state_at({0, 1, 0}, {0, 0, 0}, {0, 0, 0}, {Ox, 0, 0}, w);
  // Roll rate with net rotor momentum along +Y: the body is pushed about -Z by J_r Wr Ox / Izz.
  const StateVector d = derivative(c, f, 0.0, x0, Inputs{});
  EXPECT_NEAR(d[idx::omega + 2], -Jr * Wr * Ox / Izz, tol(kRoundOff));
  EXPECT_EQ(d[idx::omega + 0], 0.0);
  // (Ox, Oz) then rotate at nu = J_r Wr / sqrt(Ixx Izz): Ox = Ox0 cos(nu t),
  // Oz = -Ox0 sqrt(Ixx/Izz) sin(nu t) (C off, so yaw from U4 does not couple).
  const double nu = Jr * Wr / std::sqrt(Ixx * Izz);
  const double period = 2 * pi / nu;
  const long n = std::lround(period / 1e-3);
  StateVector x = x0;
  double worst = 0.0;
  for (long i = 0; i < n; ++i) {
    x = step(c, f, i * 1e-3, x, Inputs{}, 1e-3);
    const double t = (i + 1) * 1e-3;
    worst = std::max({worst, std::abs(x[idx::omega] - Ox * std::cos(nu * t)),
                      std::abs(x[idx::omega + 2] + Ox * std::sqrt(Ixx / Izz) * std::sin(nu * t))});
  }
  std::cout << "[ gyro ] precession rate " << nu << " rad/s (period " << period
            << " s), max deviation from the analytic rates " << worst << " rad/s\n";
  EXPECT_LT(worst, tol(kPrecession) * Ox);
}

TEST(Dynamics, AttitudeHasNoGimbalLockThroughNinetyDegreesPitch) {
  // A constant pitch rate (about body Z, no torques: rotors stopped, C on but Omega x I Omega = 0
  // for a principal axis) carries theta through +-90 degrees, where Euler-angle kinematics are
  // singular; the quaternion must give R_z(Oz t) exactly.
  const FlightConfig c;
  const Factors f{false, true, false, false, false};
  const double Oz = 1.0;
  StateVector x = state_at({0, 100, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, Oz}, {0, 0, 0, 0});
  for (int i = 0; i < 3000; ++i) x = step(c, f, i * 1e-3, x, Inputs{}, 1e-3);
  EXPECT_LT((rotation_of(x) - rot_z(3.0 * Oz)).norm(), tol(kAccumulatedRoundOff));
}

TEST(Dynamics, TerminalVelocityUnderDrag) {
  FlightConfig c;
  const Factors f{false, false, true, false, false};
  const StateVector x0 = state_at({0, 1000, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0, 0});
  const StateVector x = fly_held(c, f, x0, Inputs{}, 0.0, 1e-3, 10000);
  const double vt = std::sqrt(c.vehicle.mass * c.vehicle.gravity / c.vehicle.drag_coeff[1]);
  EXPECT_NEAR(x[idx::velocity + 1], -vt, tol(kAccumulatedRoundOff));
}

TEST(Dynamics, WindForceUprightAndTilted) {
  FlightConfig c = ideal_config();
  const Factors on{false, false, false, true, false}, off{};
  const double wh = hover_speed(c.vehicle), t = 14.0, Vg = 4.5;  // gust 4.5 m/s at 14 s
  const Vehicle& v = c.vehicle;
  const double Sb = v.fill_base * pi * v.body_radius * v.body_radius;
  const double Sl = v.fill_lateral * pi * v.body_radius * v.body_height;
  for (double th : {0.0, 0.3, -0.5}) {
    const StateVector x = state_at({0, 1, 0}, {0, th, 0}, {0, 0, 0}, {0, 0, 0}, {wh, wh, wh, wh});
    const Eigen::Vector3d dV =
        (derivative(c, on, t, x, Inputs{}) - derivative(c, off, t, x, Inputs{}))
            .segment<3>(idx::velocity);
    // Along +X inertial, which in the pitched body is R_z(theta)^T e_x = [cos, -sin, 0].
    const double F = 0.61 * (Sb * std::abs(std::sin(th)) + Sl * std::cos(th)) * Vg * Vg;
    EXPECT_LT((dV - F / v.mass * Eigen::Vector3d(std::cos(th), -std::sin(th), 0)).norm(),
              tol(kRoundOff));
  }
  // No wind at ground level (profile), and direction pi/2 blows along -Z.
  const StateVector g = state_at({0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {wh, wh, wh, wh});
  EXPECT_EQ((derivative(c, on, t, g, Inputs{}) - derivative(c, off, t, g, Inputs{})).norm(), 0.0);
  c.wind.direction = pi / 2;
  const StateVector x = state_at({0, 1, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {wh, wh, wh, wh});
  const StateVector d = derivative(c, on, t, x, Inputs{});
  EXPECT_NEAR(d[idx::velocity + 2], -0.61 * Sl * Vg * Vg / v.mass, tol(kRoundOff));
}

TEST(Dynamics, OneSignTestPerFactor) {
  const FlightConfig ci = ideal_config();
  const double wh = hover_speed(ci.vehicle);
  const RotorArray hover{wh, wh, wh, wh};
  const auto diff = [](const FlightConfig& c, const Factors& a, const Factors& b,
                       const StateVector& x, const Inputs& u) {
    return StateVector(derivative(c, a, 10.0, x, u) - derivative(c, b, 10.0, x, u));
  };
  // C: yawing (Oy > 0) while moving along +X body: -Omega x V = +Oy Vx e_z.
  {
    const StateVector x = state_at({0, 1, 0}, {0, 0, 0}, {2, 0, 0}, {0, 1, 0}, hover);
    const StateVector d = diff(ci, Factors{false, true}, Factors{}, x, {});
    EXPECT_NEAR(d[idx::velocity + 2], 2.0, tol(kRoundOff));
    // Rotation about X and Z couples into Y: (Izz - Ixx)/Iyy Ox Oz (eq 13).
    const StateVector y = state_at({0, 1, 0}, {0, 0, 0}, {0, 0, 0}, {1, 0, 1}, hover);
    const StateVector e = diff(ci, Factors{false, true}, Factors{}, y, {});
    const Inertia& I = ci.vehicle.inertia;
    EXPECT_NEAR(e[idx::omega + 1], (I.Izz - I.Ixx) / I.Iyy, tol(kRoundOff));
    EXPECT_GT(e[idx::omega + 1], 0.0);
  }
  // G: net rotor spin +Y and a roll rate: pitch acceleration about -Z.
  {
    const StateVector x =
        state_at({0, 1, 0}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {300, 100, 300, 100});
    EXPECT_LT(diff(ci, Factors{true}, Factors{}, x, {})[idx::omega + 2], 0.0);
  }
  // D: decelerates every body velocity component.
  {
    const StateVector x = state_at({0, 1, 0}, {0.2, 0.1, 0}, {1, -2, 3}, {0, 0, 0}, hover);
    const StateVector d = diff(ci, Factors{false, false, true}, Factors{}, x, {});
    for (int i = 0; i < 3; ++i) EXPECT_LT(d[idx::velocity + i] * x[idx::velocity + i], 0.0);
  }
  // W: upright, wind along +X pushes along +X.
  {
    const StateVector x = state_at({0, 1, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, hover);
    EXPECT_GT(diff(ci, Factors{false, false, false, true}, Factors{}, x, {})[idx::velocity], 0.0);
  }
  // R: bldc spinning up the +Y rotors (1, 3) reacts on the body about -Y.
  {
    const FlightConfig cb;
    const StateVector x = state_at({0, 1, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, hover);
    Inputs u;
    u.rotor_speed_cmd = {wh + 20, wh, wh + 20, wh};
    const StateVector d = diff(cb, Factors{false, false, false, false, true}, Factors{}, x, u);
    EXPECT_LT(d[idx::omega + 1], 0.0);
    const StateVector dx = derivative(cb, Factors{}, 0.0, x, u);
    const double Wr_dot = dx[idx::rotor_speed] - dx[idx::rotor_speed + 1] +
                          dx[idx::rotor_speed + 2] - dx[idx::rotor_speed + 3];
    EXPECT_NEAR(d[idx::omega + 1], -cb.vehicle.rotor_inertia * Wr_dot / cb.vehicle.inertia.Iyy,
                tol(kRoundOff));
  }
}

// Independent formulation: inertial-frame Newton-Euler with rotation matrices. Forces and torques
// are built from first principles (gravity inertial, thrust/drag rotated out of the body, wind
// inertial, rotor torques from r x F, gyro as -omega_i x h_i); the inertial angular momentum
// L = R I R^T omega_i obeys dL/dt = tau_i, so omega_i_dot = I_i^-1 (tau_i - dI_i/dt omega_i)
// with dI_i/dt = Rdot I R^T + R I Rdot^T, Rdot = [omega_i]x R; then Omega_dot = R^T omega_i_dot,
// V_dot = R^T a_i - R^T (omega_i x v_i).
Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0;
  return W;
}

void inertial_formulation(const FlightConfig& c, double t, const StateVector& x, const Inputs& u,
                          Eigen::Vector3d& V_dot, Eigen::Vector3d& Om_dot) {
  const Vehicle& v = c.vehicle;
  const Eigen::Matrix3d R = rotation_of(x);
  const Eigen::Vector3d Vb = velocity_body(x), Om = omega_body(x);
  const RotorArray w = rotor_speeds(x);
  const Eigen::Vector3d wi = R * Om, vi = R * Vb;
  const auto layout = rotor_layout(v);
  Eigen::Vector3d F_body = Eigen::Vector3d::Zero(), M_body = Eigen::Vector3d::Zero();
  double h = 0.0, h_dot = 0.0;
  for (int k = 0; k < kRotors; ++k) {
    const Eigen::Vector3d Fk(0, v.thrust_coeff * w[k] * w[k], 0);
    F_body += Fk;
    M_body += layout[k].position.cross(Fk) -
              layout[k].spin * v.drag_torque_coeff * w[k] * w[k] * Eigen::Vector3d::UnitY();
    const double wd = c.motor.model == MotorModel::ideal
                          ? 0.0
                          : bldc(c.motor, v, w[k], u.rotor_speed_cmd[k]).accel;
    h += v.rotor_inertia * layout[k].spin * w[k];
    h_dot += v.rotor_inertia * layout[k].spin * wd;
  }
  for (int i = 0; i < 3; ++i) F_body[i] -= v.drag_coeff[i] * std::abs(Vb[i]) * Vb[i];
  M_body -= h_dot * Eigen::Vector3d::UnitY();  // reaction to spinning the rotors up
  const double y = x[idx::position + 1];
  const double gust = gust_speed(c.wind, t) * (y > 0 ? std::pow(y, 0.1) : 0.0);
  const Eigen::Vector3d vw =
      gust * Eigen::Vector3d(std::cos(c.wind.direction), 0, -std::sin(c.wind.direction)) +
      u.turbulence;
  const Eigen::Vector3d n = R * Eigen::Vector3d::UnitY();
  const double cc = std::abs(n.dot(vw.normalized()));
  const double Se = v.fill_base * pi * v.body_radius * v.body_radius * cc +
                    v.fill_lateral * pi * v.body_radius * v.body_height * std::sqrt(1 - cc * cc);
  const Eigen::Vector3d F_wind_i = 0.61 * Se * vw.squaredNorm() * vw.normalized();
  const Eigen::Vector3d a_i = (R * F_body + F_wind_i) / v.mass + Eigen::Vector3d(0, -v.gravity, 0);
  V_dot = R.transpose() * a_i - R.transpose() * wi.cross(vi);
  const Eigen::Matrix3d I =
      Eigen::Vector3d(v.inertia.Ixx, v.inertia.Iyy, v.inertia.Izz).asDiagonal();
  const Eigen::Vector3d h_i = R * Eigen::Vector3d(0, h, 0);
  const Eigen::Vector3d tau_i = R * M_body - wi.cross(h_i);
  const Eigen::Matrix3d Rdot = hat(wi) * R;
  const Eigen::Matrix3d Ii = R * I * R.transpose();
  const Eigen::Matrix3d Ii_dot = Rdot * I * R.transpose() + R * I * Rdot.transpose();
  const Eigen::Vector3d wi_dot = Ii.inverse() * (tau_i - Ii_dot * wi);
  Om_dot = R.transpose() * wi_dot;
}

TEST(Dynamics, AgreesWithAnIndependentInertialFrameFormulation) {
  random::Stream rng(31, 0, random::Purpose::test);
  for (MotorModel mm : {MotorModel::ideal, MotorModel::bldc}) {
    FlightConfig c;
    c.motor.model = mm;
    c.vehicle.inertia = {0.081, 0.142, 0.11};  // all different, so no term hides
    for (int i = 0; i < 200; ++i) {
      const auto U = [&](double a, double b) { return a + (b - a) * rng.uniform(); };
      const StateVector x =
          state_at({U(-5, 5), U(0.1, 30), U(-5, 5)}, {U(-3, 3), U(-1.5, 1.5), U(-3, 3)},
                   {U(-5, 5), U(-5, 5), U(-5, 5)}, {U(-4, 4), U(-4, 4), U(-4, 4)},
                   {U(0, 300), U(0, 300), U(0, 300), U(0, 300)});
      Inputs u;
      u.rotor_speed_cmd = {U(0, 300), U(0, 300), U(0, 300), U(0, 300)};
      u.turbulence = {U(-2, 2), U(-2, 2), U(-2, 2)};
      c.wind.direction = U(-pi, pi);
      const double t = U(0, 25);
      const StateVector d = derivative(c, all_factors(), t, x, u);
      Eigen::Vector3d Vd, Od;
      inertial_formulation(c, t, x, u, Vd, Od);
      const double sV = 1.0 + Vd.norm(), sO = 1.0 + Od.norm();
      EXPECT_LT((d.segment<3>(idx::velocity) - Vd).norm(), tol(kIndependentFormulation) * sV);
      EXPECT_LT((d.segment<3>(idx::omega) - Od).norm(), tol(kIndependentFormulation) * sO);
      EXPECT_LT((d.segment<3>(idx::position) - rotation_of(x) * velocity_body(x)).norm(),
                tol(kRoundOff) * (1 + velocity_body(x).norm()));
    }
  }
}

TEST(Dynamics, OutputsReportMotorsWindAndTotals) {
  const FlightConfig c;
  const double wh = hover_speed(c.vehicle);
  const StateVector x =
      state_at({0, 1, 0}, {0.1, 0.2, 0}, {1, 0, 0}, {0.1, 0, 0}, {wh, wh, wh, wh});
  Inputs u;
  u.rotor_speed_cmd = {wh + 10, wh, wh, wh};
  u.turbulence = {0, 0.5, 0};
  Outputs o;
  const StateVector d = derivative(c, all_factors(), 14.0, x, u, &o);
  const MotorPoint p = bldc(c.motor, c.vehicle, wh, wh + 10);
  EXPECT_EQ(o.motor_voltage[0], p.voltage);
  EXPECT_EQ(o.motor_current[0], p.current);
  EXPECT_LT((o.wind_inertial - Eigen::Vector3d(4.5, 0.5, 0)).norm(), tol(kRoundOff));
  EXPECT_LT((o.force_body - c.vehicle.mass * d.segment<3>(idx::velocity)).norm(), tol(kRoundOff));
  const Eigen::Vector3d I(c.vehicle.inertia.Ixx, c.vehicle.inertia.Iyy, c.vehicle.inertia.Izz);
  EXPECT_LT((o.torque_body - I.cwiseProduct(d.segment<3>(idx::omega))).norm(), tol(kRoundOff));
}

// The recorders' cheap path gives exactly derivative()'s motor and wind outputs (bit for bit:
// the golden metrics and rerun checks depend on it), for both motor models.
TEST(Dynamics, MotorAndWindOutputsEqualThoseOfTheDerivative) {
  for (const MotorModel model : {MotorModel::bldc, MotorModel::ideal}) {
    FlightConfig c;
    c.motor.model = model;
    const double wh = hover_speed(c.vehicle);
    const StateVector x = state_at({0.3, 2.5, -1}, {0.4, -0.2, 0.1}, {1, 0.1, -0.05},
                                   {0.2, -0.1, 0.3}, {wh + 3, wh - 7, wh + 1, wh});
    Inputs u;
    u.rotor_speed_cmd = {wh + 20, wh - 15, wh, wh + 5};
    u.turbulence = {0.2, -0.1, 0.3};
    Outputs full, cheap;
    (void)derivative(c, all_factors(), 10.5, x, u, &full);
    motor_outputs(c, x, u, cheap);
    EXPECT_EQ(cheap.motor_voltage, full.motor_voltage);
    EXPECT_EQ(cheap.motor_current, full.motor_current);
    EXPECT_EQ(ambient_wind(Plant(c), 10.5, x, u), full.wind_inertial);
  }
}

// A plant refers to its configuration; building one from a temporary would dangle.
static_assert(!std::is_constructible_v<Plant, FlightConfig&&>);
static_assert(std::is_constructible_v<Plant, const FlightConfig&>);

TEST(Dynamics, Rk4IsFourthOrderOnTheFullModel) {
  // Full model: every factor, bldc motors off their commands (the stiff speed loop is excited),
  // wind in a smooth part of a gust step, a turbulence input; no velocity component crosses 0
  // (|V| V is not twice differentiable there) and no voltage saturates.
  FlightConfig c;
  const double wh = hover_speed(c.vehicle);
  Inputs u;
  u.rotor_speed_cmd = {1.01 * wh, 1.02 * wh, 1.01 * wh, 1.0 * wh};
  u.turbulence = {0.3, -0.3, -0.4};  // keeps n . e_wind away from 0 (|c| is not smooth there)
  const StateVector x0 = state_at({0, 1, 0}, {0.05, 0.1, 0.2}, {-2, 1, 1.5}, {0.1, -0.2, 0.05},
                                  {1.01 * wh + 2, 1.02 * wh - 2, 1.01 * wh + 1, wh - 1});
  const double t0 = 9.5, T = 1.0;
  const auto rhs = [&](double t, const StateVector& x) {
    return derivative(c, all_factors(), t, x, u);
  };
  Dopri5Options opt;
  opt.rel_tol = 1e-14;
  opt.abs_tol = 1e-14;
  Dopri5Stats st;
  const StateVector ref = dopri5_integrate(rhs, t0, t0 + T, x0, opt, &st);
  opt.rel_tol = opt.abs_tol = 1e-13;
  const double ref_err = (dopri5_integrate(rhs, t0, t0 + T, x0, opt) - ref).norm();
  double err[3];
  const double dts[3] = {1e-3, 5e-4, 2.5e-4};
  for (int j = 0; j < 3; ++j) {
    StateVector x = x0;
    const long n = std::lround(T / dts[j]);
    for (long i = 0; i < n; ++i) {
      x = rk4_step(rhs, t0 + i * dts[j], x, dts[j]);
      // The premise: the trajectory stays where the right-hand side is smooth.
      Outputs o;
      derivative(c, all_factors(), t0 + (i + 1) * dts[j], x, u, &o);
      for (int k = 0; k < 3; ++k) ASSERT_GT(x[idx::velocity + k] * x0[idx::velocity + k], 0.0);
      ASSERT_LT(rotation_of(x).col(1).dot(o.wind_inertial.normalized()), -0.05);
      for (double volt : o.motor_voltage) ASSERT_TRUE(volt > 0.0 && volt < c.motor.voltage_max);
    }
    err[j] = (x - ref).norm();
  }
  std::cout << "[ rk4 order ] errors at dt = 1, 0.5, 0.25 ms: " << err[0] << ", " << err[1] << ", "
            << err[2] << "; ratios " << err[0] / err[1] << ", " << err[1] / err[2]
            << "; DOPRI5 reference: " << st.accepted << " steps, change from rtol 1e-13 to 1e-14 "
            << ref_err << "\n";
  EXPECT_NEAR(err[0] / err[1], 16.0, tol(kOrderRatio) * 16.0 / test::tol_scale());
  EXPECT_NEAR(err[1] / err[2], 16.0, tol(kOrderRatio) * 16.0 / test::tol_scale());
  // The rtol 1e-13 answer's error bounds the 1e-14 one's (about 10x smaller) from above.
  EXPECT_LT(ref_err, 0.05 * err[2]) << "reference not accurate enough to see the RK4 error";
}

}  // namespace
}  // namespace quadmc::model
