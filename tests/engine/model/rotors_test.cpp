// Rotor forces and torques of MODEL.md section 2, derived from r_k x F_k and the spin directions:
// the layout and hover speed of rotors.hpp, the thrust and torques as the reference model
// (tests/support) states them, which lanes/rhs_test holds the kernel's torques to.
#include "quadmc/model/rotors.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "quadmc/random/stream.hpp"
#include "support/reference_model.hpp"
#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

using reference::gyro_torque;
using reference::net_rotor_speed;
using reference::rotor_accel_torque;
using reference::rotor_torque;
using reference::total_thrust;
using test::tol;
using namespace test::tolerance;

// Torque of all rotors on the body from first principles: sum r_k x (b w_k^2 e_y) plus each
// rotor's drag torque d w_k^2 opposite to its spin (spin_k e_y).
Eigen::Vector3d torque_from_geometry(const Vehicle& v, const RotorArray& w) {
  Eigen::Vector3d M = Eigen::Vector3d::Zero();
  const auto layout = rotor_layout(v);
  for (int k = 0; k < kRotors; ++k) {
    const Eigen::Vector3d F(0.0, v.thrust_coeff * w[k] * w[k], 0.0);
    M += layout[k].position.cross(F);
    M += -layout[k].spin * v.drag_torque_coeff * w[k] * w[k] * Eigen::Vector3d::UnitY();
  }
  return M;
}

TEST(Rotors, LayoutIsModelMdSection2) {
  const Vehicle v;
  const auto r = rotor_layout(v);
  const double l = v.arm_length;
  EXPECT_EQ(r[0].position, Eigen::Vector3d(-l, 0, 0));
  EXPECT_EQ(r[1].position, Eigen::Vector3d(0, 0, l));
  EXPECT_EQ(r[2].position, Eigen::Vector3d(l, 0, 0));
  EXPECT_EQ(r[3].position, Eigen::Vector3d(0, 0, -l));
  EXPECT_EQ(r[0].spin, 1.0);
  EXPECT_EQ(r[1].spin, -1.0);
  EXPECT_EQ(r[2].spin, 1.0);
  EXPECT_EQ(r[3].spin, -1.0);
}

TEST(Rotors, TorqueEqualsSumOfRCrossFPlusDragTorques) {
  const Vehicle v;
  random::Stream rng(11, 0, random::Purpose::test);
  for (int i = 0; i < 100; ++i) {
    const RotorArray w{400 * rng.uniform(), 400 * rng.uniform(), 400 * rng.uniform(),
                       400 * rng.uniform()};
    const Eigen::Vector3d M = rotor_torque(v, w);
    EXPECT_LT((M - torque_from_geometry(v, w)).norm(), tol(kRoundOff)) << "M = " << M.transpose();
  }
}

TEST(Rotors, EachTorqueSign) {
  const Vehicle v;
  const double wh = hover_speed(v);
  const RotorArray hover{wh, wh, wh, wh};
  EXPECT_LT(rotor_torque(v, hover).norm(), tol(kRoundOff));
  const auto with = [&](int k, double dw) {
    RotorArray w = hover;
    w[k] += dw;
    return rotor_torque(v, w);
  };
  // Rotor 3 (+l X) faster: positive torque about Z (U3, pitch); rotor 1 faster: negative.
  EXPECT_GT(with(2, 10)[2], 0.0);
  EXPECT_LT(with(0, 10)[2], 0.0);
  // Rotor 4 (-l Z) faster: positive torque about X (U2, roll); rotor 2 faster: negative.
  EXPECT_GT(with(3, 10)[0], 0.0);
  EXPECT_LT(with(1, 10)[0], 0.0);
  // Rotors 2, 4 spin about -Y: speeding them up yaws the body about +Y (U4 > 0); 1, 3: -Y.
  EXPECT_GT(with(1, 10)[1], 0.0);
  EXPECT_GT(with(3, 10)[1], 0.0);
  EXPECT_LT(with(0, 10)[1], 0.0);
  EXPECT_LT(with(2, 10)[1], 0.0);
  // Pitch pair does not roll, roll pair does not pitch.
  EXPECT_EQ(with(2, 10)[0], 0.0);
  EXPECT_EQ(with(3, 10)[2], 0.0);
}

TEST(Rotors, HoverThrustBalancesWeight) {
  const Vehicle v;
  const double wh = hover_speed(v);
  EXPECT_NEAR(total_thrust(v, {wh, wh, wh, wh}), v.mass * v.gravity, tol(kRoundOff));
}

TEST(Rotors, GyroTorqueIsMinusOmegaCrossRotorMomentum) {
  const Vehicle v;
  random::Stream rng(12, 0, random::Purpose::test);
  for (int i = 0; i < 50; ++i) {
    const RotorArray w{300 * rng.uniform(), 300 * rng.uniform(), 300 * rng.uniform(),
                       300 * rng.uniform()};
    const Eigen::Vector3d Om(rng.normal(), rng.normal(), rng.normal());
    // Angular momentum of the rotors from the layout's spin directions.
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    const auto layout = rotor_layout(v);
    for (int k = 0; k < kRotors; ++k)
      h += v.rotor_inertia * layout[k].spin * w[k] * Eigen::Vector3d::UnitY();
    EXPECT_NEAR(net_rotor_speed(w), w[0] - w[1] + w[2] - w[3], tol(kRoundOff));
    EXPECT_LT((gyro_torque(v, Om, net_rotor_speed(w)) - (-Om.cross(h))).norm(), tol(kRoundOff));
  }
}

TEST(Rotors, RotorAccelerationReactsOppositeToSpinUp) {
  const Vehicle v;
  // Spinning up the +Y rotors (Wr_dot > 0) pushes the body about -Y.
  const Eigen::Vector3d M = rotor_accel_torque(v, 100.0);
  EXPECT_NEAR(M[1], -v.rotor_inertia * 100.0, tol(kRoundOff));
  EXPECT_EQ(M[0], 0.0);
  EXPECT_EQ(M[2], 0.0);
}

}  // namespace
}  // namespace quadmc::model
