// model::step: the one place the state is projected back onto its constraints, and the choice of
// integrator by cfg.integrator.kind.
#include "quadmc/model/step.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "quadmc/model/integrator.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/rotors.hpp"
#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

using test::tol;
using namespace test::tolerance;

StateVector tumbling_state(double w) {
  StateVector x = initial_state();
  x[idx::position + 1] = 5.0;
  x.segment<3>(idx::omega) << 3.0, -2.0, 4.0;
  for (int k = 0; k < kRotors; ++k) x[idx::rotor_speed + k] = w;
  return x;
}

TEST(Step, KeepsTheQuaternionUnitAndMatchesPlainRk4) {
  const FlightConfig c;
  const Factors f{true, true, true, true, true};
  const double wh = hover_speed(c.vehicle);
  Inputs u;
  u.rotor_speed_cmd = {wh, wh, wh, wh};
  StateVector x = tumbling_state(wh);
  const StateVector raw = rk4_step(
      [&](double t, const StateVector& s) { return derivative(c, f, t, s, u); }, 0.0, x, 1e-3);
  const StateVector stepped = step(c, f, 0.0, x, u, 1e-3);
  EXPECT_NEAR(stepped.segment<4>(idx::attitude).norm(), 1.0, tol(kRoundOff));
  // Renormalisation only moves the quaternion, by RK4's O(dt^5) drift of |q|.
  EXPECT_LT((stepped - raw).norm(), tol(kRenormalisationShift));
  EXPECT_EQ(stepped.segment<3>(idx::position), raw.segment<3>(idx::position));
  for (int i = 0; i < 5000; ++i) x = step(c, f, i * 1e-3, x, u, 1e-3);
  EXPECT_NEAR(x.segment<4>(idx::attitude).norm(), 1.0, tol(kRoundOff));
}

TEST(Step, RenormalisesTheQuaternionToUnitNormAndPositiveScalar) {
  // At rest with the rotors alike nothing turns the body, so only the projection moves q.
  const FlightConfig c;
  StateVector x = initial_state();
  x.segment<4>(idx::attitude) << -0.9, 0.3, -0.2, 0.1;  // not unit, negative scalar
  const Eigen::Matrix3d before = rotation_of(x);
  const StateVector y = step(c, Factors{}, 0.0, x, Inputs{}, 1e-3);
  EXPECT_NEAR(y.segment<4>(idx::attitude).norm(), 1.0, tol(kRoundOff));
  EXPECT_GE(y[idx::attitude], 0.0);
  EXPECT_LT((rotation_of(y) - before).norm(), tol(kRoundOff));
}

TEST(Step, RotorSpeedsNeverGoNegative) {
  // Motors braking hard to a zero command: RK4 may overshoot below 0; step clips at 0.
  FlightConfig c;
  c.motor.voltage_max = 12.0;
  StateVector x = tumbling_state(1.0);
  Inputs u;  // command 0
  for (int i = 0; i < 200; ++i) {
    x = step(c, Factors{}, i * 1e-3, x, u, 1e-3);
    for (int k = 0; k < kRotors; ++k) ASSERT_GE(x[idx::rotor_speed + k], 0.0);
  }
}

TEST(Step, Dopri5KindAgreesWithRk4ToItsLocalError) {
  FlightConfig c;
  const Factors f{true, true, true, true, true};
  const double wh = hover_speed(c.vehicle);
  Inputs u;
  u.rotor_speed_cmd = {wh + 3, wh, wh - 2, wh};
  const StateVector x = tumbling_state(wh);
  const StateVector a = step(c, f, 2.0, x, u, 1e-3);
  c.integrator.kind = IntegratorKind::dopri5;
  const StateVector b = step(c, f, 2.0, x, u, 1e-3);
  // One RK4 step's error is dominated by the speed loop: (|lambda| dt)^5 / 120 = 7.5e-5 of the
  // 3 rad/s offset (|lambda| dt = 0.39), i.e. ~2e-4 rad/s; the slow states far less.
  EXPECT_LT((a - b).norm(), tol(kRk4SpeedLoopStepError));
  // The rest sees it only through the rotor-acceleration torque (measured 7e-8).
  EXPECT_LT((a - b).head<idx::rotor_speed>().norm(), tol(kRk4SlowStateStepError));
  EXPECT_GT((a - b).norm(), 0.0);
}

}  // namespace
}  // namespace quadmc::model
