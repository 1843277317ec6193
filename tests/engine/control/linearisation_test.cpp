// The hover linearisation of model (20) against finite differences of MODEL.md's rotor torques
// and thrust through the controller's mixer (an independent route to the same gains).
#include "quadmc/control/linearisation.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "quadmc/model/rotors.hpp"
#include "support/reference_model.hpp"
#include "support/tolerance.hpp"

namespace quadmc::control {
namespace {

// The mixer of controller.hpp applied to the hover speed.
RotorArray mix(double wc, double dx, double dz, double dyaw) {
  return {wc + dx - dyaw, wc - dz + dyaw, wc - dx - dyaw, wc + dz + dyaw};
}

TEST(Linearisation, HoverSpeedBalancesWeight) {
  const Vehicle v;
  const HoverLinearisation h = linearise_hover(v);
  EXPECT_NEAR(4.0 * v.thrust_coeff * h.hover_speed * h.hover_speed, v.mass * v.gravity,
              test::tol(test::tolerance::kRoundOff));
  EXPECT_NEAR(h.hover_speed, model::hover_speed(v),
              test::tol(test::tolerance::kRoundOff) * h.hover_speed);
}

TEST(Linearisation, ChannelGainsMatchCentralDifferencesOfTheTorques) {
  Vehicle v;
  v.inertia = {0.07, 0.11, 0.13};  // distinct, so a swapped axis shows
  const HoverLinearisation h = linearise_hover(v);
  const double w = h.hover_speed, eps = 1e-3, g = v.gravity;
  auto diff = [&](auto channel) { return (channel(eps) - channel(-eps)) / (2.0 * eps); };
  // Pitch pair: Omega_z' = U3 / Izz, theta' = Omega_z, Vx' = -g theta -> Vx''' = -g U3'/Izz.
  const double kx = diff([&](double d) {
    return -g * reference::rotor_torque(v, mix(w, d, 0, 0)).z() / v.inertia.Izz;
  });
  // Roll pair: Omega_x' = U2 / Ixx, gamma' = Omega_x, Vz' = +g gamma.
  const double kz = diff([&](double d) {
    return g * reference::rotor_torque(v, mix(w, 0, d, 0)).x() / v.inertia.Ixx;
  });
  const double ky =
      diff([&](double d) { return reference::total_thrust(v, mix(w + d, 0, 0, 0)) / v.mass; });
  const double kyaw = diff(
      [&](double d) { return reference::rotor_torque(v, mix(w, 0, 0, d)).y() / v.inertia.Iyy; });
  // Central differences of quadratics are exact up to round-off of the O(1) sums.
  EXPECT_NEAR(kx, h.k_x, test::tol(test::tolerance::kQuadraticDifference) * h.k_x);
  EXPECT_NEAR(kz, h.k_z, test::tol(test::tolerance::kQuadraticDifference) * h.k_z);
  EXPECT_NEAR(ky, h.k_y, test::tol(test::tolerance::kQuadraticDifference) * h.k_y);
  EXPECT_NEAR(kyaw, h.k_yaw, test::tol(test::tolerance::kQuadraticDifference) * h.k_yaw);
  EXPECT_GT(h.k_x, 0.0);
  EXPECT_GT(h.k_z, 0.0);
  EXPECT_GT(h.k_y, 0.0);
  EXPECT_GT(h.k_yaw, 0.0);
  // The other channels do not leak into the pitch torque (the mixer decouples them).
  EXPECT_NEAR(reference::rotor_torque(v, mix(w, 0, 5, 7)).z(), 0.0,
              test::tol(test::tolerance::kRoundOff));
}

}  // namespace
}  // namespace quadmc::control
