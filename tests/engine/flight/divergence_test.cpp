// Divergence detection: each check on a constructed state, and whole flights that must end with
// a failure status, the time and a message instead of throwing.
#include "quadmc/flight/divergence.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "quadmc/control/gains.hpp"
#include "quadmc/model/rotation.hpp"
#include "recorder.hpp"

namespace quadmc::flight {
namespace {

namespace idx = model::idx;

model::StateVector hovering() {
  model::StateVector x = model::initial_state();
  x[idx::position + 1] = 1.0;
  return x;
}

TEST(Divergence, EachCheck) {
  const Limits lim;
  EXPECT_EQ(check_divergence(hovering(), lim).status, Status::ok);

  model::StateVector x = hovering();
  x[idx::omega + 1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(check_divergence(x, lim).status, Status::diverged);

  x = hovering();
  x[idx::velocity] = 1.01 * lim.max_speed;
  EXPECT_EQ(check_divergence(x, lim).status, Status::diverged);

  x = hovering();
  x[idx::omega + 2] = 1.01 * lim.max_rate;
  EXPECT_EQ(check_divergence(x, lim).status, Status::diverged);

  x = hovering();
  x[idx::position] = 1.01 * lim.max_distance;
  EXPECT_EQ(check_divergence(x, lim).status, Status::diverged);

  // Rolled by 89 degrees: still ok; by 91 degrees: the rotor axis points below the horizon.
  for (double deg : {89.0, 91.0}) {
    x = hovering();
    const Eigen::Quaterniond q = model::quaternion_from_euler({deg * M_PI / 180.0, 0.0, 0.0});
    x.segment<4>(idx::attitude) << q.w(), q.x(), q.y(), q.z();
    EXPECT_EQ(check_divergence(x, lim).status, deg < 90.0 ? Status::ok : Status::tilt_exceeded)
        << deg;
  }
}

// The squared-norm shortcut gives the verdict (and the reported value) of comparing the norm
// itself, on vectors within a few ulps of each limit, past it and far below it, for limits
// small, ordinary, huge, infinite and negative.
TEST(Divergence, ShortcutGivesTheNormsVerdictAtTheLimit) {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  long near = 0;
  for (double limit :
       {1e-3, 0.7, 50.0, 1e4, 3e150, 1e200, std::numeric_limits<double>::infinity(), -1.0}) {
    Limits lim;
    lim.max_speed = limit;
    for (int n = 0; n < 20000; ++n) {
      Eigen::Vector3d d(unit(gen), unit(gen), unit(gen));
      if (d.norm() == 0.0) continue;
      d /= d.norm();
      const double L = std::isfinite(limit) ? std::abs(limit) : 1e300;
      // Around the limit by -8..+8 ulps of the norm, or anywhere in [0, 2 L].
      double r = n % 2 ? L * (1.0 + (n % 17 - 8) * std::numeric_limits<double>::epsilon())
                       : L * (1.0 + unit(gen));
      const Eigen::Vector3d v = r * d;
      model::StateVector x = hovering();
      x.segment<3>(idx::velocity) = v;
      if (!x.allFinite()) continue;
      const double norm = v.norm();
      const Verdict got = check_divergence(x, lim);
      const bool over = norm > limit;
      ASSERT_EQ(got.status, over ? Status::diverged : Status::ok)
          << "limit " << limit << " |v| " << norm;
      if (over) {
        ASSERT_EQ(got.value, norm);
      }
      near += std::abs(norm - L) <= 16 * std::numeric_limits<double>::epsilon() * L ? 1 : 0;
    }
  }
  EXPECT_GT(near, 10000);  // the boundary was really probed
}

// Positive velocity feedback on x (negative gains) makes the pitch channel run away.
TEST(Divergence, AbsurdGainsEndTheFlightWithAStatus) {
  FlightConfig cfg;
  cfg.controller.derive_gains = false;
  const control::Gains good = control::resolve_gains(Controller{}, cfg.vehicle);
  cfg.controller.altitude = good.altitude;
  cfg.controller.velocity_y = good.velocity_y;
  cfg.controller.velocity_z = good.velocity_z;
  cfg.controller.yaw = good.yaw;
  cfg.controller.velocity_x = {-good.velocity_x.kp, -good.velocity_x.kd, -good.velocity_x.kdd};
  testing::Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_TRUE(o.status == Status::diverged || o.status == Status::tilt_exceeded ||
              o.status == Status::crashed)
      << kStatusNames[static_cast<int>(o.status)] << ": " << o.message;
  EXPECT_LT(o.end_time, cfg.scenario.duration);
  EXPECT_FALSE(o.message.empty());
  EXPECT_EQ(rec.finishes, 1);
  EXPECT_EQ(static_cast<long>(rec.samples.size()), o.steps);
}

// A 60 m/s gust at 1 m altitude blows the vehicle over or away.
TEST(Divergence, HugeWindEndsTheFlightWithAStatus) {
  FlightConfig cfg;
  cfg.wind.max_speed = 100.0;
  cfg.wind.gusts = {{5.0, 60.0, 1.0}};
  testing::Recorder rec;
  const Outcome o = testing::fly_recorded(cfg, testing::full(), rec);
  EXPECT_NE(o.status, Status::ok);
  EXPECT_NE(o.status, Status::error) << o.message;
  EXPECT_GT(o.end_time, 5.0);
  EXPECT_LT(o.end_time, cfg.scenario.duration);
  EXPECT_FALSE(o.message.empty());
  // Without the wind factor the same config flies the whole scenario.
  EXPECT_EQ(testing::fly_recorded(cfg, testing::no_friction(), rec).status, Status::ok);
}

}  // namespace
}  // namespace quadmc::flight
