// The production right-hand side (the kernel at width 1, model::derivative) against the
// independent reference model (tests/support/reference_model.hpp) on random states: every
// combination of the five factors on and off, bldc motors with and without feed-forward and the
// speed loop's D term, ideal motors, mean wind with and without gusts, turbulence inputs, states
// below the ground (no profile), unnormalised quaternions and saturated motors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "quadmc/model/dynamics.hpp"
#include "support/reference_model.hpp"
#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

namespace tl = test::tolerance;

struct Point {
  StateVector x;
  Inputs u;
  double t;
};

Point random_point(std::mt19937_64& g, int kind) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Point p;
  for (int i = 0; i < idx::size; ++i) p.x[i] = u(g);
  p.x[idx::position + 1] = kind % 5 == 0 ? -0.2 * std::abs(u(g)) : 3.0 * (u(g) + 1.0);
  for (int i = 0; i < 3; ++i) p.x[idx::velocity + i] *= 5.0;
  for (int i = 0; i < 3; ++i) p.x[idx::omega + i] *= 3.0;
  for (int r = 0; r < kRotors; ++r) {
    const double w = 400.0 + 200.0 * u(g);
    p.x[idx::rotor_speed + r] = w;
    p.u.rotor_speed_cmd[r] = kind % 6 == 2 ? 0.0 : (kind % 6 == 3 ? 900.0 : w + 30.0 * u(g));
  }
  p.u.turbulence =
      kind % 4 == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(2.0 * u(g), 0.5 * u(g), 2.0 * u(g));
  p.t = 15.0 * (u(g) + 1.0);  // before, during and after the default gusts
  return p;
}

// The largest difference of dx/dt and of every output, each over its block's scale (1 + the
// reference block's largest magnitude), in all factor combinations of `cfg`.
double worst_residual(const FlightConfig& cfg, const std::string& what) {
  const Plant plant(cfg);
  std::mt19937_64 g(11);
  double worst = 0.0;
  const auto blocks = [](const auto& a, const auto& b, double& w) {
    double scale = 1.0;
    for (int i = 0; i < static_cast<int>(b.size()); ++i) scale = std::max(scale, std::abs(b[i]));
    for (int i = 0; i < static_cast<int>(b.size()); ++i)
      w = std::max(w, std::abs(a[i] - b[i]) / scale);
  };
  for (int mask = 0; mask < 32; ++mask) {
    const Factors f{(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0, (mask & 8) != 0,
                    (mask & 16) != 0};
    for (int round = 0; round < 40; ++round) {
      const Point p = random_point(g, round);
      Outputs got, want;
      const StateVector a = derivative(plant, f, p.t, p.x, p.u, &got);
      const StateVector b = reference::derivative(cfg, f, p.t, p.x, p.u, &want);
      double w = 0.0;
      blocks(a.segment<3>(idx::position), b.segment<3>(idx::position), w);
      blocks(a.segment<3>(idx::velocity), b.segment<3>(idx::velocity), w);
      blocks(a.segment<4>(idx::attitude), b.segment<4>(idx::attitude), w);
      blocks(a.segment<3>(idx::omega), b.segment<3>(idx::omega), w);
      blocks(a.segment<4>(idx::rotor_speed), b.segment<4>(idx::rotor_speed), w);
      blocks(got.force_body, want.force_body, w);
      blocks(got.torque_body, want.torque_body, w);
      blocks(got.wind_inertial, want.wind_inertial, w);
      blocks(got.motor_voltage, want.motor_voltage, w);
      blocks(got.motor_current, want.motor_current, w);
      EXPECT_LE(w, test::tol(tl::kReferenceModel))
          << what << ", factors " << mask << ", round " << round;
      worst = std::max(worst, w);
    }
  }
  std::cout << "[ reference model ] " << what << ": largest scaled residual " << worst << "\n";
  return worst;
}

TEST(Rhs, AgreesWithTheReferenceModelInEveryFactorCombination) {
  worst_residual(FlightConfig{}, "defaults (bldc, feed-forward, gusts)");
}

TEST(Rhs, AgreesWithTheReferenceModelForEveryMotorAndWind) {
  FlightConfig no_ff;
  no_ff.motor.speed_feedforward = false;
  no_ff.motor.speed_kd = 2e-3;
  worst_residual(no_ff, "bldc without feed-forward, speed kd");
  FlightConfig ideal;
  ideal.motor.model = MotorModel::ideal;
  worst_residual(ideal, "ideal motors");
  FlightConfig calm;
  calm.wind.initial_speed = 0.0;
  calm.wind.gusts.clear();
  worst_residual(calm, "no mean wind");
  FlightConfig profile;
  profile.wind.profile_ref_altitude = 2.5;
  profile.wind.profile_exponent = 0.3;
  profile.wind.direction = 0.7;
  worst_residual(profile, "another profile and direction");
}

// The comparison can fail: the reference with the drag factor's sign flipped is far outside the
// tolerance (so the tolerance is not wider than the physics it checks).
TEST(Rhs, TheToleranceSeparatesAFlippedDragSign) {
  const FlightConfig cfg;
  const Plant plant(cfg);
  std::mt19937_64 g(3);
  const Point p = random_point(g, 1);
  const Factors drag_only{false, false, true, false, false};
  const StateVector with = derivative(plant, drag_only, p.t, p.x, p.u);
  const StateVector without =
      derivative(plant, Factors{false, false, false, false, false}, p.t, p.x, p.u);
  const Eigen::Vector3d drag_accel = (with - without).segment<3>(idx::velocity);
  const Eigen::Vector3d want =
      (reference::derivative(cfg, drag_only, p.t, p.x, p.u) -
       reference::derivative(cfg, Factors{false, false, false, false, false}, p.t, p.x, p.u))
          .segment<3>(idx::velocity);
  EXPECT_GT(drag_accel.norm(), 1.0);
  EXPECT_GT((drag_accel + want).norm(), 1e6 * tl::kReferenceModel * drag_accel.norm());
  EXPECT_LE((drag_accel - want).norm(), test::tol(tl::kReferenceModel) * (1.0 + want.norm()));
}

}  // namespace
}  // namespace quadmc::model
