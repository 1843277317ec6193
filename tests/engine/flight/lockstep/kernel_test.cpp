// The lockstep kernel (engine/src/flight/lockstep/kernel.inl) against model::step and
// model::rotation_of, bit for bit, lane by lane, on random states that reach every branch the
// scalar code has: altitudes at and below the ground (no profile), a negative quaternion scalar
// part (the renormalisation's sign), an unnormalised quaternion, rotor speeds slightly below zero
// (the clip) and far above the command (voltage saturation at 0 and at the maximum), zero wind,
// feed-forward off, the speed loop's D term, ideal motors. Every level this CPU runs, every width;
// the kernel's wind profile (Kernel::profile) against MeanWind::profile_factor too.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

#include "../engine/src/flight/lockstep/consts.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/step.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::flight::lockstep {
namespace {

namespace idx = model::idx;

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
  for (const Simd level : {Simd::sse2, Simd::avx2, Simd::avx512}) {
    if (!simd_supported(level)) continue;
    for (const int B : {1, 2, 4, 8}) {
      const Kernel kern = kernel(level, B);
      ASSERT_NE(kern.step, nullptr);
      ASSERT_NE(kern.profile, nullptr);
      for (int round = 0; round < 40; ++round) {
        const double t = 0.37 * round;  // before, during and after the gusts
        Case c[8];
        alignas(64) double x[idx::size * 8], rot[9 * 8], cmd[4 * 8], turb[3 * 8], fac[5 * 8],
            prof[8], gust[3 * 8];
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
        const StepIO io{x, rot, cmd, turb, fac, prof, gust, t, h};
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
        }
      }
    }
  }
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

}  // namespace
}  // namespace quadmc::flight::lockstep
