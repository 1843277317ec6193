// The model's kernel (engine/src/model/lanes/kernel.inl) at every width against model::step (its
// width 1) and
// model::rotation_of, bit for bit, lane by lane, on random states that reach every branch the
// scalar code has: altitudes at and below the ground (no profile), a negative quaternion scalar
// part (the renormalisation's sign), an unnormalised quaternion, rotor speeds slightly below zero
// (the clip) and far above the command (voltage saturation at 0 and at the maximum), zero wind,
// feed-forward off, the speed loop's D term, ideal motors. Every level this CPU runs, every width;
// also the Euler angles and the motors' outputs at the new state against euler_from_rotation and
// model::motor_outputs, the quick divergence pass against check_divergence, the kernel's wind
// profile (Kernel::profile) against MeanWind::profile_factor, and its Dryden filter
// (Kernel::turbulence) with its memo of the altitude scales, and series (Kernel::moments), against
// the scalar filter's own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "../engine/src/flight/lockstep/batch.hpp"
#include "../engine/src/model/lanes/consts.hpp"
#include "quadmc/flight/divergence.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/step.hpp"
#include "quadmc/model/turbulence.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::flight::lockstep {
namespace {

namespace idx = model::idx;
using model::lanes::Consts;
using model::lanes::consts_of;
using model::lanes::kWidths;
using model::lanes::set_lane;
using model::lanes::TurbulenceIO;

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

struct Case {
  model::StateVector x;
  model::Inputs u;
  Factors f;
};

Case random_case(std::mt19937_64& g, int kind) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Case c;
  for (int i = 0; i < idx::size; ++i) c.x[i] = u(g);
  c.x[idx::position + 1] =
      kind % 5 == 0 ? -0.2 * std::abs(u(g)) : (kind % 7 == 0 ? 0.0 : 3.0 * (u(g) + 1.0));
  for (int i = 0; i < 3; ++i) c.x[idx::velocity + i] *= 5.0;
  for (int i = 0; i < 3; ++i) c.x[idx::omega + i] *= 3.0;
  if (kind % 3 == 0) c.x[idx::attitude] = -std::abs(c.x[idx::attitude]);  // w < 0
  for (int r = 0; r < kRotors; ++r) {
    const double w = 400.0 + 200.0 * u(g);
    c.x[idx::rotor_speed + r] = kind % 4 == 1 && r == 2 ? -1e-3 : w;
    c.u.rotor_speed_cmd[r] = kind % 6 == 2 ? 0.0 : (kind % 6 == 3 ? 900.0 : w + 30.0 * u(g));
  }
  c.u.turbulence = Eigen::Vector3d(u(g), 0.3 * u(g), u(g));
  if (kind % 11 == 0) c.u.turbulence.setZero();
  const unsigned bits = static_cast<unsigned>(g());
  c.f = {(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0, (bits & 8) != 0, (bits & 16) != 0};
  return c;
}

// f(level, B, kernel) for every level this CPU runs and every width, each kernel complete; stops
// at the first fatal failure, as the loops it replaces did.
template <class F>
void for_each_kernel(F&& f) {
  for (const Simd level : {Simd::sse2, Simd::avx2, Simd::avx512}) {
    if (!simd_supported(level)) continue;
    for (const int B : kWidths) {
      const Kernel kern = kernel_of(level, B);
      ASSERT_NE(kern.step, nullptr);
      ASSERT_NE(kern.profile, nullptr);
      ASSERT_NE(kern.moments, nullptr);
      ASSERT_NE(kern.turbulence, nullptr);
      f(level, B, kern);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

// Lane l flies cfgs[l % cfgs.size()] (every configuration with the same motor model and
// feed-forward switch, as a batch's lanes have).
void check(const std::vector<FlightConfig>& cfgs, const std::string& what) {
  std::vector<model::Plant> plants;
  for (const auto& cfg : cfgs) plants.emplace_back(cfg);
  Consts k{};
  for (int l = 0; l < kMaxLanes; ++l) {
    const std::size_t c = static_cast<std::size_t>(l) % cfgs.size();
    set_lane(k, l, cfgs[c], plants[c]);
  }
  std::mt19937_64 g(7);
  const double h = cfgs[0].integrator.dt;
  int passed = 0, caught = 0;  // lanes of tight limits the quick pass passed and failed
  for_each_kernel([&](Simd level, int B, const Kernel& kern) {
    for (int round = 0; round < 40; ++round) {
      const double t = 0.37 * round;  // before, during and after the gusts
      Case c[8];
      alignas(64) double x[idx::size * 8], rot[9 * 8], euler[3 * 8], motor[8 * 8], fine[8],
          limit_sq[3 * 8], cmd[4 * 8], turb[3 * 8], fac[5 * 8], prof[8], gust[3 * 8], vin[3 * 8];
      Limits limits[8];
      for (int l = 0; l < B; ++l) {
        const model::Plant& plant = plants[static_cast<std::size_t>(l) % cfgs.size()];
        c[l] = random_case(g, round * 8 + l);
        for (int i = 0; i < idx::size; ++i) x[i * B + l] = c[l].x[i];
        for (int r = 0; r < 4; ++r) cmd[r * B + l] = c[l].u.rotor_speed_cmd[r];
        for (int i = 0; i < 3; ++i) turb[i * B + l] = c[l].u.turbulence[i];
        const Factors& f = c[l].f;
        const bool on[5] = {f.centripetal, f.gyro, f.drag, f.wind, f.rotor_inertia};
        for (int i = 0; i < 5; ++i) fac[i * B + l] = on[i] ? 1.0 : 0.0;
        prof[l] = plant.wind.profile_factor(c[l].x[idx::position + 1]);
        if (l % 3 == 1) limits[l] = {4.0, 2.5, 5.0};     // about half the random states exceed them
        if (l % 3 == 2) limits[l] = {-1.0, 100.0, 1e4};  // always the full check
        const double lim[3] = {limits[l].max_speed, limits[l].max_rate, limits[l].max_distance};
        for (int v = 0; v < 3; ++v) limit_sq[v * B + l] = quick_limit_sq(lim[v]);
        gust[0 * B + l] = plant.wind.gust_speed(t);
        gust[1 * B + l] = plant.wind.gust_speed(t + 0.5 * h);
        gust[2 * B + l] = plant.wind.gust_speed(t + h);
      }
      // The kernel's profile (the batch's first stage and turbulence) is the scalar one.
      double kernel_prof[8];
      kern.profile(k, x + (idx::position + 1) * B, kernel_prof);
      for (int l = 0; l < B; ++l)
        ASSERT_TRUE(same(kernel_prof[l], prof[l]))
            << what << ", " << simd_name(level) << " x" << B << ", lane " << l << ", y "
            << x[(idx::position + 1) * B + l] << ": profile " << kernel_prof[l] << " vs "
            << prof[l];
      const StepIO io{x, rot, euler, motor, fine, limit_sq, cmd, turb, fac, prof, gust, t, h, vin};
      kern.step(k, io);
      for (int l = 0; l < B; ++l) {
        const model::Plant& plant = plants[static_cast<std::size_t>(l) % cfgs.size()];
        const model::StateVector want = model::step(plant, c[l].f, t, c[l].x, c[l].u, h);
        const Eigen::Matrix3d R = model::rotation_of(want);
        const std::string where = what + ", " + simd_name(level) + " x" + std::to_string(B) +
                                  ", round " + std::to_string(round) + ", lane " +
                                  std::to_string(l);
        for (int i = 0; i < idx::size; ++i)
          ASSERT_TRUE(same(x[i * B + l], want[i]))
              << where << ", x[" << i << "] " << x[i * B + l] << " vs " << want[i];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            ASSERT_TRUE(same(rot[(3 * i + j) * B + l], R(i, j))) << where << ", R" << i << j;
        // The observers' inertial velocity, as fill_sample multiplies it.
        const Eigen::Vector3d vb = model::velocity_body(want);
        const Eigen::Vector3d vi = R * vb;
        for (int i = 0; i < 3; ++i)
          ASSERT_TRUE(same(vin[i * B + l], vi[i]))
              << where << ", velocity_inertial " << i << ": " << vin[i * B + l] << " vs " << vi[i];
        const Eigen::Vector3d e = model::euler_from_rotation(R);
        for (int i = 0; i < 3; ++i)
          ASSERT_TRUE(same(euler[i * B + l], e[i]))
              << where << ", euler " << i << ": " << euler[i * B + l] << " vs " << e[i];
        // The quick pass is check_divergence's verdict wherever no norm is within 4 eps of its
        // limit (never, in random states) and no limit is negative.
        const bool ok = check_divergence(want, R, limits[l]).status == Status::ok;
        ASSERT_EQ(fine[l], ok && l % 3 != 2 ? 1.0 : 0.0) << where << ", quick divergence pass";
        if (l % 3 == 1) ++(ok ? passed : caught);
        model::Outputs out;
        model::motor_outputs(cfgs[static_cast<std::size_t>(l) % cfgs.size()], want, c[l].u, out);
        for (int r = 0; r < kRotors; ++r) {
          ASSERT_TRUE(same(motor[r * B + l], out.motor_voltage[r]))
              << where << ", voltage " << r << ": " << motor[r * B + l] << " vs "
              << out.motor_voltage[r];
          ASSERT_TRUE(same(motor[(4 + r) * B + l], out.motor_current[r]))
              << where << ", current " << r << ": " << motor[(4 + r) * B + l] << " vs "
              << out.motor_current[r];
        }
      }
    }
  });
  EXPECT_GT(passed, 0) << what;
  EXPECT_GT(caught, 0) << what;
}

void check(const FlightConfig& cfg, const std::string& what) {
  check(std::vector<FlightConfig>{cfg}, what);
}

TEST(LockstepKernel, OneStepEqualsModelStepOnRandomStates) {
  check(FlightConfig{}, "defaults");
}

TEST(LockstepKernel, MotorVariantsToo) {
  FlightConfig no_ff;
  no_ff.motor.speed_feedforward = false;
  no_ff.motor.speed_kd = 2e-3;
  check(no_ff, "no feed-forward, speed kd");
  FlightConfig ideal;
  ideal.motor.model = MotorModel::ideal;
  check(ideal, "ideal motors");
  FlightConfig calm;
  calm.wind.initial_speed = 0.0;
  calm.wind.gusts.clear();
  check(calm, "no mean wind");
}

// A lane whose state is not finite never passes the quick divergence check, whichever element
// it is and whatever the others hold.
TEST(LockstepKernel, TheQuickDivergencePassFailsEveryNonFiniteLane) {
  const FlightConfig cfg;
  const model::Plant plant(cfg);
  Consts k{};
  for (int l = 0; l < kMaxLanes; ++l) set_lane(k, l, cfg, plant);
  const double bad[] = {std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::quiet_NaN()};
  for_each_kernel([&](Simd level, int B, const Kernel& kern) {
    for (int i = 0; i < idx::size; ++i) {
      for (const double b : bad) {
        alignas(64) double x[idx::size * 8], rot[9 * 8], euler[3 * 8], motor[8 * 8], fine[8],
            limit_sq[3 * 8], cmd[4 * 8] = {}, turb[3 * 8] = {}, fac[5 * 8], prof[8] = {},
                                     gust[3 * 8] = {}, vin[3 * 8];
        const model::StateVector hover = model::initial_state();
        for (int l = 0; l < B; ++l) {
          for (int j = 0; j < idx::size; ++j) x[j * B + l] = hover[j];
          for (int v = 0; v < 3; ++v) limit_sq[v * B + l] = quick_limit_sq(100.0);
          for (int f = 0; f < 5; ++f) fac[f * B + l] = 1.0;
        }
        const int lane = (i + 1) % B;
        x[i * B + lane] = b;
        kern.step(
            k, {x, rot, euler, motor, fine, limit_sq, cmd, turb, fac, prof, gust, 0.0, 1e-3, vin});
        for (int l = 0; l < B; ++l)
          ASSERT_EQ(fine[l], l == lane ? 0.0 : 1.0)
              << simd_name(level) << " x" << B << ", x[" << i << "] = " << b << " in lane " << lane
              << ", lane " << l;
      }
    }
  });
}

// Lanes of different samples in one batch: every value the kernel reads differs from lane to
// lane (vehicle, motor gains, wind direction, profile, gusts), and each lane still equals
// model::step on its own configuration.
TEST(LockstepKernel, LanesOfDifferentConfigurationsEachEqualTheirOwnModelStep) {
  std::vector<FlightConfig> cfgs(5);
  for (std::size_t i = 0; i < cfgs.size(); ++i) {
    FlightConfig& c = cfgs[i];
    const double s = 1.0 + 0.07 * static_cast<double>(i);
    c.vehicle.mass *= s;
    c.vehicle.inertia.Ixx *= s;
    c.vehicle.inertia.Iyy /= s;
    c.vehicle.inertia.Izz *= 1.0 + 0.5 * (s - 1.0);
    c.vehicle.rotor_inertia *= 2.0 - s;
    c.vehicle.drag_coeff[1] *= s * s;
    c.vehicle.thrust_coeff *= 1.0 + 0.01 * static_cast<double>(i);
    c.motor.speed_kp *= s;
    c.motor.voltage_max *= 1.0 - 0.02 * static_cast<double>(i);
    c.wind.direction = 0.6 * static_cast<double>(i);
    c.wind.profile_exponent = 0.1 + 0.05 * static_cast<double>(i);
    c.wind.profile_ref_altitude = s;
    c.wind.pressure_coeff *= s;
    c.wind.gusts[1].peak = 1.0 + static_cast<double>(i);
    c.wind.gusts[0].start = 0.3 * static_cast<double>(i);
  }
  check(cfgs, "five configurations");
  for (auto& c : cfgs) c.motor.model = MotorModel::ideal;
  check(cfgs, "five configurations, ideal motors");
}

// The kernel keeps each lane's memo of the Dryden altitude scales, as turbulence::scales(p, y, V,
// memo) does: a lane whose altitude in feet moved gets turbulence::altitude_scales' bits (its two
// powers by model::pow at the kernel's width), one whose altitude in feet is the memo's keeps the
// memo as it is (here deliberately wrong scales, so that keeping shows). Altitudes below the floor
// (h_ft stays at min_altitude's), inside the model's range and above its 1000 ft cap; every level
// and width.
TEST(LockstepKernel, TheAltitudeMemoGivesTheDrydenScalesOfTheScalarPath) {
  namespace tb = model::turbulence;
  FlightConfig cfg;
  cfg.wind.turbulence.enabled = true;
  cfg.wind.turbulence.w20 = 7.5;
  const Turbulence& turb = cfg.wind.turbulence;
  const model::Plant plant(cfg);
  const Consts k = consts_of(cfg, plant);
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> altitude(-5.0, 400.0);
  int kept = 0, fresh = 0;
  for_each_kernel([&](Simd level, int B, const Kernel& kern) {
    for (int round = 0; round < 200; ++round) {
      alignas(64) double x[idx::size * 8] = {}, rot[9 * 8] = {}, gust[8] = {}, prof[8] = {},
                                       alt[5 * 8], normals[4 * 8] = {}, state[4 * 8] = {},
                                       turb_out[3 * 8];
      double y[8];
      bool keep[8];
      for (int l = 0; l < B; ++l) {
        y[l] = altitude(g);
        keep[l] = (round + l) % 3 == 0;
        x[(idx::position + 1) * B + l] = y[l];
        x[idx::attitude * B + l] = 1.0;
        rot[0 * B + l] = rot[4 * B + l] = rot[8 * B + l] = 1.0;
        // The memo: this altitude's h_ft with bogus scales, or another altitude's (or none).
        const double h = tb::altitude_ft(turb, y[l]);
        const double memo[5] = {keep[l] ? h : (round % 2 == 0 ? -1.0 : h + 0.5), 1.0, 2.0, 3.0,
                                4.0};
        for (int i = 0; i < 5; ++i) alt[i * B + l] = memo[i];
      }
      kern.turbulence(k, {x, rot, gust, prof, alt, normals, state, turb_out, 1e-3});
      for (int l = 0; l < B; ++l) {
        const tb::AltitudeScales want = tb::altitude_scales(turb, y[l]);
        const double w[5] = {want.h_ft, want.Lw, want.Luv, want.sigma_w, want.sigma_uv};
        const double bogus[5] = {want.h_ft, 1.0, 2.0, 3.0, 4.0};
        const std::string where = std::string(simd_name(level)) + " x" + std::to_string(B) +
                                  ", y " + std::to_string(y[l]);
        for (int i = 0; i < 5; ++i)
          ASSERT_TRUE(same(alt[i * B + l], keep[l] ? bogus[i] : w[i]))
              << where << (keep[l] ? ", kept" : ", fresh") << ", value " << i << ": "
              << alt[i * B + l];
        (keep[l] ? kept : fresh) += 1;
      }
    }
  });
  EXPECT_GT(kept, 0);
  EXPECT_GT(fresh, 0);
}

// The vertical filter's series at the kernel's width: lanes whose sums stop after different
// numbers of terms (x from 1e-8 to just under kSeriesBelow, and 0; the usual dt / tau_w is 3e-4 to
// 3e-3) each equal turbulence::moment_integrals bit for bit, on every level and width.
TEST(LockstepKernel, MomentsEqualTheScalarSeriesLaneByLane) {
  std::mt19937_64 g(12);
  std::uniform_real_distribution<double> decade(-8.0, std::log10(model::turbulence::kSeriesBelow));
  for_each_kernel([&](Simd level, int B, const Kernel& kern) {
    for (int round = 0; round < 500; ++round) {
      double x[8], i[3][8];
      for (int l = 0; l < B; ++l) x[l] = std::pow(10.0, decade(g));
      if (round == 0) x[0] = 0.0;
      if (round == 1) x[B - 1] = std::nextafter(model::turbulence::kSeriesBelow, 0.0);
      kern.moments(x, i[0], i[1], i[2]);
      for (int l = 0; l < B; ++l) {
        double want[3];
        model::turbulence::moment_integrals(x[l], want[0], want[1], want[2]);
        for (int n = 0; n < 3; ++n)
          ASSERT_TRUE(same(i[n][l], want[n]))
              << simd_name(level) << " x" << B << ", lane " << l << ", x " << x[l] << ": I" << n
              << " " << i[n][l] << " vs " << want[n];
      }
    }
  });
}

// The Dryden filter at the kernel's width against the scalar loop's turbulence::scales, step and
// inertial, lane by lane and bit for bit: lanes of different configurations (wind direction,
// Dryden parameters, airspeed floor), random attitudes, velocities, winds, altitudes (below the
// floor to above the cap) and states, airspeeds under the floor, and steps from 1e-4 s to 1 s,
// so dt / tau_w reaches the closed forms as well as the series.
TEST(LockstepKernel, TurbulenceEqualsTheScalarFilterLaneByLane) {
  namespace tb = model::turbulence;
  std::mt19937_64 g(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<FlightConfig> cfgs(3);
  for (std::size_t i = 0; i < cfgs.size(); ++i) {
    Turbulence& p = cfgs[i].wind.turbulence;
    p.enabled = true;
    p.w20 = 5.0 + 5.0 * static_cast<double>(i);
    p.min_airspeed = 0.5 + static_cast<double>(i);
    cfgs[i].wind.direction = 1.1 * static_cast<double>(i) - 0.4;
  }
  std::vector<model::Plant> plants;
  for (const auto& cfg : cfgs) plants.emplace_back(cfg);
  Consts k{};
  for (int l = 0; l < kMaxLanes; ++l)
    set_lane(k, l, cfgs[static_cast<std::size_t>(l) % 3], plants[static_cast<std::size_t>(l) % 3]);
  int closed_forms = 0;
  for_each_kernel([&](Simd level, int B, const Kernel& kern) {
    for (int round = 0; round < 300; ++round) {
      const double dt = std::pow(10.0, -4.0 + 4.0 * (u(g) + 1.0) / 2.0);
      const double t = 5.0 * (u(g) + 1.0);
      alignas(64) double x[idx::size * 8] = {}, rot[9 * 8], gust[8], prof[8], alt[5 * 8],
                                       normals[4 * 8], state[4 * 8], turb[3 * 8];
      tb::State want_state[8];
      Eigen::Vector3d want_turb[8];
      for (int l = 0; l < B; ++l) {
        const std::size_t c = static_cast<std::size_t>(l) % 3;
        const model::Plant& plant = plants[c];
        model::StateVector xs = model::initial_state();
        for (int i = 0; i < 4; ++i) xs[idx::attitude + i] = u(g);
        const double scale = round % 4 == 0 ? 0.01 : 15.0;  // under the airspeed floor, or not
        for (int i = 0; i < 3; ++i) xs[idx::velocity + i] = scale * u(g);
        xs[idx::position + 1] = 60.0 * (u(g) + 1.0) + (round % 5 == 0 ? 300.0 : -5.0);
        const Eigen::Matrix3d R = model::rotation_of(xs);
        for (int i = 0; i < idx::size; ++i) x[i * B + l] = xs[i];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) rot[(3 * i + j) * B + l] = R(i, j);
        const double y = xs[idx::position + 1];
        gust[l] = plant.wind.gust_speed(t);
        prof[l] = plant.wind.profile_factor(y);
        const tb::AltitudeScales a = tb::altitude_scales(cfgs[c].wind.turbulence, y);
        // The memo: this altitude's scales in some lanes, none yet (h_ft -1) in the others.
        const double av[5] = {(round + l) % 2 == 0 ? a.h_ft : -1.0, a.Lw, a.Luv, a.sigma_w,
                              a.sigma_uv};
        alt[4 * B + l] = av[4];
        tb::State s{0.7 * normal(g), 0.7 * normal(g), 0.5 * normal(g), 0.7 * normal(g)};
        const double sv[4] = {s.u, s.v, s.w1, s.w2};
        double nl[tb::kNormalsPerStep];
        for (int i = 0; i < 4; ++i) {
          nl[i] = normal(g);
          alt[i * B + l] = av[i];  // [4] above
          normals[i * B + l] = nl[i];
          state[i * B + l] = sv[i];
        }
        // As the scalar loop (flight.cpp) does it.
        const Eigen::Vector3d v_rel = R * model::velocity_body(xs) - plant.wind.at(t, y);
        const tb::Scales sc = tb::scales(a, cfgs[c].wind.turbulence, v_rel.norm());
        closed_forms += dt / sc.tau_w >= tb::kSeriesBelow ? 1 : 0;
        want_state[l] = tb::step(s, sc, dt, nl);
        want_turb[l] = tb::inertial(want_state[l], sc, plant.wind.direction());
      }
      kern.turbulence(k, {x, rot, gust, prof, alt, normals, state, turb, dt});
      for (int l = 0; l < B; ++l) {
        const std::string where = std::string(simd_name(level)) + " x" + std::to_string(B) +
                                  ", round " + std::to_string(round) + ", lane " +
                                  std::to_string(l) + ", dt " + std::to_string(dt);
        const tb::State& w = want_state[l];
        const double sv[4] = {w.u, w.v, w.w1, w.w2};
        for (int i = 0; i < 4; ++i)
          ASSERT_TRUE(same(state[i * B + l], sv[i]))
              << where << ", state " << i << ": " << state[i * B + l] << " vs " << sv[i];
        for (int i = 0; i < 3; ++i)
          ASSERT_TRUE(same(turb[i * B + l], want_turb[l][i]))
              << where << ", wind " << i << ": " << turb[i * B + l] << " vs " << want_turb[l][i];
      }
    }
  });
  EXPECT_GT(closed_forms, 0);
}

}  // namespace
}  // namespace quadmc::flight::lockstep
