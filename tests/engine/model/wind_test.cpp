// Systematic wind, MODEL.md section 5: gusts (eq 18), profile (eq 19), direction, effective area
// and force (eq 10-12 generalised). The area and the force are the reference model's
// (tests/support), which lanes/rhs_test holds the kernel's wind force to.
#include "quadmc/model/wind.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "quadmc/model/rotation.hpp"
#include "support/reference_model.hpp"
#include "support/tolerance.hpp"

namespace quadmc::model {
namespace {

using reference::effective_area;
using reference::wind_force_inertial;
using test::tol;
using namespace test::tolerance;
constexpr double pi = std::numbers::pi;

TEST(Wind, Fig4GustSpeeds) {
  const Wind w;  // defaults: the Fig. 4 case, V_w0 = 0.5, steps (0,1,7) (9,4.5,5) (16,0,2) (19,1,5)
  // Hand values: mid-step the cosine term is 1 - cos(pi/2) = 1, i.e. half way from V0 to Vm.
  struct Point {
    double t, v;
  };
  const Point pts[] = {
      {0.0, 0.5},    // step 1 starts from V_w0 = 0.5
      {3.5, 0.75},   // half way 0.5 -> 1 (t - t0 = d/2)
      {7.0, 1.0},    // step 1 done
      {9.0, 1.0},    // held until step 2 starts from 1.0
      {11.5, 2.75},  // half way 1 -> 4.5
      {14.0, 4.5},   // step 2 done
      {16.0, 4.5},   // held; step 3 starts from 4.5
      {17.0, 2.25},  // half way 4.5 -> 0
      {18.0, 0.0},   // step 3 done
      {19.0, 0.0},   // held; step 4 starts from 0
      {21.5, 0.5},   // half way 0 -> 1
      {24.0, 1.0},   // step 4 done
      {25.0, 1.0},   // held
  };
  for (const Point& p : pts) EXPECT_NEAR(gust_speed(w, p.t), p.v, tol(kRoundOff)) << "t = " << p.t;
  // A quarter into step 2: 1 + 3.5/2 (1 - cos(pi/4)).
  EXPECT_NEAR(gust_speed(w, 10.25), 1.0 + 1.75 * (1.0 - std::cos(pi / 4)), tol(kRoundOff));
  // Before the first step: V_w0.
  Wind late = w;
  late.gusts.front().start = 2.0;
  EXPECT_EQ(gust_speed(late, 1.0), 0.5);
}

TEST(Wind, GustNeverExceedsTheAdmissibleMaximumAndChainsFromTheClippedSpeed) {
  Wind w;
  w.initial_speed = 0.0;
  w.gusts = {{0.0, 8.0, 2.0}, {3.0, 1.0, 2.0}};
  w.max_speed = 5.0;
  for (double t = 0.0; t <= 6.0; t += 0.01) EXPECT_LE(gust_speed(w, t), 5.0);
  EXPECT_EQ(gust_speed(w, 2.5), 5.0);
  // Step 2 starts from the clipped 5, half way to 1 at t = 4.
  EXPECT_NEAR(gust_speed(w, 4.0), 3.0, tol(kRoundOff));
  // Overlapping steps: step 2 starts from wherever step 1 is at its start.
  Wind o;
  o.initial_speed = 0.0;
  o.gusts = {{0.0, 4.0, 2.0}, {1.0, 0.0, 2.0}};
  EXPECT_NEAR(gust_speed(o, 1.0), 2.0, tol(kRoundOff));
  EXPECT_NEAR(gust_speed(o, 2.0), 1.0, tol(kRoundOff));
}

// Eq (18) walked from the start at every call, as written in MODEL.md: the oracle for MeanWind,
// which works each step's starting speed out once.
double gust_by_walking_the_chain(const Wind& w, double t) {
  const auto clip = [&](double v) { return std::clamp(v, 0.0, w.max_speed); };
  const auto along = [](const GustStep& s, double v0, double tt) {
    if (tt >= s.start + s.duration) return s.peak;
    return v0 + 0.5 * (s.peak - v0) * (1.0 - std::cos(pi * (tt - s.start) / s.duration));
  };
  double speed = clip(w.initial_speed), v0 = speed;
  const GustStep* prev = nullptr;
  for (const GustStep& s : w.gusts) {
    if (t < s.start) break;
    v0 = prev ? clip(along(*prev, v0, s.start)) : speed;
    speed = clip(along(s, v0, t));
    prev = &s;
  }
  return speed;
}

TEST(Wind, PrecomputedChainEqualsWalkingItAtEveryCallBitForBit) {
  Wind fig4;  // the defaults
  Wind clipped;
  clipped.initial_speed = 7.0;  // above max_speed: starts clipped
  clipped.gusts = {{1.0, 8.0, 2.0}, {2.5, 1.0, 2.0}, {2.5, 3.0, 0.5}, {6.0, 0.0, 1.0}};
  Wind none;
  none.gusts.clear();
  for (const Wind& w : {fig4, clipped, none}) {
    const MeanWind field(w);
    for (int i = -100; i <= 26'000; ++i) {
      const double t = i * 1e-3;
      ASSERT_EQ(field.gust_speed(t), gust_by_walking_the_chain(w, t)) << "t = " << t;
    }
  }
}

TEST(Wind, AltitudeProfileAt0_1_10_50m) {
  Wind w;
  w.initial_speed = 3.0;  // Fig. 5: V_0y = 3 m/s
  w.gusts.clear();
  // 3 (y/1)^0.1: 10^0.1 = 1.25892541, 50^0.1 = 1.47875764.
  EXPECT_EQ(mean_wind(w, 0.0, 0.0).norm(), 0.0);
  EXPECT_EQ(mean_wind(w, 0.0, -1.0).norm(), 0.0);
  EXPECT_NEAR(mean_wind(w, 0.0, 1.0).norm(), 3.0, tol(kRoundOff));
  EXPECT_NEAR(mean_wind(w, 0.0, 10.0).norm(), 3.77677624, tol(kHandValue));
  EXPECT_NEAR(mean_wind(w, 0.0, 50.0).norm(), 4.43627291, tol(kHandValue));
}

TEST(Wind, DirectionIsMeasuredLikeYaw) {
  Wind w;
  w.direction = 0.0;
  EXPECT_LT((wind_direction(w) - Eigen::Vector3d::UnitX()).norm(), tol(kRoundOff));
  w.direction = pi / 2;
  EXPECT_LT((wind_direction(w) + Eigen::Vector3d::UnitZ()).norm(), tol(kRoundOff));
  // Same as yawing the body X axis by psi_w.
  w.direction = 0.7;
  EXPECT_LT((wind_direction(w) - rot_y(0.7) * Eigen::Vector3d::UnitX()).norm(), tol(kRoundOff));
}

TEST(Wind, EffectiveAreaUprightAndSingleAxisTiltsIsEquation12) {
  const Vehicle v;
  const double r = v.body_radius, h = v.body_height, a = v.fill_lateral, b = v.fill_base;
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ez = -Eigen::Vector3d::UnitZ();
  const auto axis = [](const Eigen::Vector3d& e) {
    return Eigen::Vector3d(rotation_from_euler(e).col(1));
  };
  // Upright: only half the lateral surface, alpha pi r h.
  EXPECT_NEAR(effective_area(v, axis({0, 0, 0}), ex), a * pi * r * h, tol(kRoundOff));
  for (double ang : {0.1, 0.4, -0.3, 1.2}) {
    // Wind along X, pitch theta (about Z): (12)'s form beta pi r^2 |s| + alpha pi r h c.
    EXPECT_NEAR(effective_area(v, axis({0, ang, 0}), ex),
                b * pi * r * r * std::abs(std::sin(ang)) + a * pi * r * h * std::cos(ang),
                tol(kRoundOff));
    // Wind along -Z (psi_w = pi/2), roll gamma (about X): the same form in gamma.
    EXPECT_NEAR(effective_area(v, axis({ang, 0, 0}), ez),
                b * pi * r * r * std::abs(std::sin(ang)) + a * pi * r * h * std::cos(ang),
                tol(kRoundOff));
    // Roll does not change the area facing a wind along X; yaw never does.
    EXPECT_NEAR(effective_area(v, axis({ang, 0, 0}), ex), a * pi * r * h, tol(kRoundOff));
    EXPECT_NEAR(effective_area(v, axis({0, 0, ang}), ex), a * pi * r * h, tol(kRoundOff));
  }
}

TEST(Wind, ForceIsAlongTheWindWithPressureTimesAreaTimesSpeedSquared) {
  const Vehicle v;
  const Wind w;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d vw(4.5, 0.0, 0.0);
  const Eigen::Vector3d F = wind_force_inertial(v, w, n, vw);
  const double S = v.fill_lateral * pi * v.body_radius * v.body_height;
  EXPECT_NEAR(F[0], 0.61 * S * 4.5 * 4.5, tol(kRoundOff));
  EXPECT_EQ(F[1], 0.0);
  EXPECT_EQ(F[2], 0.0);
  // Total wind with a turbulent part: along the total vector, |v|^2, area for its direction.
  const Eigen::Vector3d vt(3.0, 1.0, -2.0);
  const Eigen::Vector3d Ft = wind_force_inertial(v, w, n, vt);
  EXPECT_LT(Ft.normalized().cross(vt.normalized()).norm(), tol(kRoundOff));
  EXPECT_GT(Ft.dot(vt), 0.0);
  EXPECT_NEAR(Ft.norm(), 0.61 * effective_area(v, n, vt.normalized()) * vt.squaredNorm(),
              tol(kRoundOff));
  EXPECT_EQ(wind_force_inertial(v, w, n, Eigen::Vector3d::Zero()).norm(), 0.0);
}

}  // namespace
}  // namespace quadmc::model
