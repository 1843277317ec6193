// Attitude conventions of MODEL.md section 1: R_t = R_y(psi) R_z(theta) R_x(gamma), eq (2) and (6),
// quaternion kinematics (the right-hand side's, model::derivative) and the Euler rate map for this
// order.
#include "quadmc/model/rotation.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "quadmc/model/dynamics.hpp"
#include "quadmc/random/stream.hpp"
#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

using test::tol;
using namespace test::tolerance;

Eigen::Vector3d random_euler(random::Stream& rng) {
  const double pi = std::numbers::pi;
  return {pi * (2 * rng.uniform() - 1), 0.99 * pi / 2 * (2 * rng.uniform() - 1),
          pi * (2 * rng.uniform() - 1)};
}

// The attitude rate of the model's right-hand side at attitude q and body rate w (everything else
// at rest): q_dot = 0.5 q (x) [0, w] as [qw, qx, qy, qz].
Eigen::Vector4d quaternion_derivative(const Eigen::Quaterniond& q, const Eigen::Vector3d& w) {
  StateVector x = initial_state();
  x.segment<4>(idx::attitude) << q.w(), q.x(), q.y(), q.z();
  x.segment<3>(idx::omega) = w;
  return derivative(FlightConfig{}, Factors{}, 0.0, x, Inputs{}).segment<4>(idx::attitude);
}

// The paper's matrix (2), multiplied out by hand from R_y(psi) R_z(theta) R_x(gamma).
Eigen::Matrix3d paper_matrix(double g, double th, double p) {
  const double cg = std::cos(g), sg = std::sin(g), ct = std::cos(th), st = std::sin(th),
               cp = std::cos(p), sp = std::sin(p);
  Eigen::Matrix3d R;
  R << cp * ct, -cp * st * cg + sp * sg, cp * st * sg + sp * cg,  //
      st, ct * cg, -ct * sg,                                      //
      -sp * ct, sp * st * cg + cp * sg, -sp * st * sg + cp * cg;
  return R;
}

TEST(Rotation, EulerMatrixIsPaperEquation2) {
  random::Stream rng(1, 0, random::Purpose::test);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d e = random_euler(rng);
    EXPECT_LT((rotation_from_euler(e) - paper_matrix(e[0], e[1], e[2])).norm(), tol(kRoundOff));
    EXPECT_LT((quaternion_from_euler(e).toRotationMatrix() - rotation_from_euler(e)).norm(),
              tol(kRoundOff));
  }
}

TEST(Rotation, SingleAxisAnglesRotateAboutTheNamedBodyAxes) {
  // Roll gamma about X, pitch theta about Z, yaw psi about Y.
  const double a = 0.3;
  EXPECT_LT(
      (rotation_from_euler({a, 0, 0}) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(),
      tol(kRoundOff));
  EXPECT_LT(
      (rotation_from_euler({0, a, 0}) * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(),
      tol(kRoundOff));
  EXPECT_LT(
      (rotation_from_euler({0, 0, a}) * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY()).norm(),
      tol(kRoundOff));
  // Positive pitch tips the rotor axis (body Y) towards -X: R_z(theta) e_y = [-sin, cos, 0].
  const Eigen::Vector3d n = rotation_from_euler({0, a, 0}) * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(n[0], -std::sin(a), tol(kRoundOff));
}

TEST(Rotation, EulerRoundTrip) {
  random::Stream rng(2, 0, random::Purpose::test);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d e = random_euler(rng);
    EXPECT_LT((euler_from_rotation(rotation_from_euler(e)) - e).norm(), tol(kEulerRoundTrip));
    EXPECT_LT((euler_from_quaternion(quaternion_from_euler(e)) - e).norm(), tol(kEulerRoundTrip));
  }
}

TEST(Rotation, GravityInBodyIsEquation6) {
  random::Stream rng(3, 0, random::Purpose::test);
  const double g = 9.81;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d e = random_euler(rng);
    const Eigen::Vector3d Fg = rotation_from_euler(e).transpose() * Eigen::Vector3d(0, -g, 0);
    const double gm = e[0], th = e[1];
    const Eigen::Vector3d eq6(-g * std::sin(th), -g * std::cos(th) * std::cos(gm),
                              g * std::cos(th) * std::sin(gm));
    EXPECT_LT((Fg - eq6).norm(), tol(kRoundOff * 10));
  }
}

TEST(Rotation, QuaternionDerivativeGivesRdotEqualsRTimesOmegaHat) {
  random::Stream rng(4, 0, random::Purpose::test);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Quaterniond q = quaternion_from_euler(random_euler(rng));
    const Eigen::Vector3d w(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector4d qd = quaternion_derivative(q, w);
    // R(q) is quadratic in q, so the central difference along q_dot is exact up to round-off.
    const double eps = 1e-3;
    const auto R_at = [&](double s) {
      return Eigen::Quaterniond(q.w() + s * qd[0], q.x() + s * qd[1], q.y() + s * qd[2],
                                q.z() + s * qd[3])
          .toRotationMatrix();
    };
    const Eigen::Matrix3d Rdot = (R_at(eps) - R_at(-eps)) / (2 * eps);
    Eigen::Matrix3d W;
    W << 0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0;
    EXPECT_LT((Rdot - q.toRotationMatrix() * W).norm(), tol(kQuadraticCentralDifference));
    // q_dot is tangent to the unit sphere.
    EXPECT_NEAR(qd.dot(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())), 0.0, tol(kRoundOff));
  }
}

TEST(Rotation, EulerRateMapOfModelMdMatchesQuaternionKinematics) {
  // d/dt of the Euler angles of q(t), by central differences along q_dot, against MODEL.md's map
  // (the paper's (3) has the sign of cos(gamma) tan(theta) flipped; that version fails here).
  random::Stream rng(5, 0, random::Purpose::test);
  for (int i = 0; i < 50; ++i) {
    Eigen::Vector3d e = random_euler(rng);
    e[1] *= 0.8;  // away from the singularity
    const Eigen::Quaterniond q = quaternion_from_euler(e);
    const Eigen::Vector3d w(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector4d qd = quaternion_derivative(q, w);
    const double h = 1e-6;
    const auto e_at = [&](double s) {
      return euler_from_quaternion(Eigen::Quaterniond(q.w() + s * qd[0], q.x() + s * qd[1],
                                                      q.y() + s * qd[2], q.z() + s * qd[3]));
    };
    const Eigen::Vector3d num = (e_at(h) - e_at(-h)) / (2 * h);
    EXPECT_LT((num - euler_rates(e, w)).norm(), tol(kEulerRateDifference))
        << "central difference, h = 1e-6";
    // The paper's (3), with the sign of cos(gamma) tan(theta) flipped, is off by 2 tan(theta) a.
    const double a = std::cos(e[0]) * w[1] - std::sin(e[0]) * w[2];
    const double paper_gamma_dot = w[0] + std::tan(e[1]) * a;
    EXPECT_NEAR(paper_gamma_dot - num[0], 2 * std::tan(e[1]) * a, tol(kEulerRateDifference));
  }
}

}  // namespace
}  // namespace quadmc::model
