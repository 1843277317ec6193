// Controlled flight under turbulence (docs/controller.md sections 1 and 5): with the
// default filtered derivative the rotor-speed commands do not chatter and the motors leave their
// voltage limits after take-off; the paper's raw differences on the same flight (same gusts, same
// turbulence draws) chatter between the limits. The raw half is what makes this test able to fail.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "quadmc/flight/flight.hpp"
#include "recorder.hpp"
#include "support/tolerance.hpp"

namespace quadmc::flight {
namespace {

namespace tl = test::tolerance;

// Per-update command jumps (every rotor) and, after take-off (t > 2 s), the time mean of the
// fraction of motors at a voltage limit (saturation_fraction's integrand, docs/metrics.md).
class ChatterMeter : public Observer {
 public:
  ChatterMeter(long ratio, double vmax) : ratio_(ratio), vmax_(vmax) {}
  bool reads_wind() const override { return false; }
  void on_step(const StepSample& s) override {
    if (step_++ % ratio_ == 0) {
      if (have_) {
        for (int k = 0; k < kRotors; ++k)
          jumps.push_back(std::abs(s.rotor_speed_cmd[k] - last_[k]));
      }
      last_ = s.rotor_speed_cmd;
      have_ = true;
    }
    if (s.t > 2.0) {
      ++airborne;
      for (double u : s.motor_voltage) saturated += (u <= 0.0 || u >= vmax_) ? 1 : 0;
    }
  }
  double p95() {
    std::sort(jumps.begin(), jumps.end());
    return jumps[static_cast<std::size_t>(0.95 * static_cast<double>(jumps.size() - 1))];
  }
  double saturated_fraction() const {
    return static_cast<double>(saturated) / (static_cast<double>(kRotors) * airborne);
  }

  std::vector<double> jumps;
  long airborne = 0, saturated = 0;

 private:
  long ratio_;
  double vmax_;
  long step_ = 0;
  bool have_ = false;
  RotorArray last_{};
};

struct Measured {
  Status status;
  double p95, saturated;
};

Measured fly_turbulent(DerivativeKind kind) {
  FlightConfig cfg;  // the paper's gusts (up to 4.5 m/s), 25 s
  cfg.wind.turbulence.enabled = true;
  // The factor-ablation study's median W20 (lognormal mu 1.6): e^1.6 = 4.95 m/s.
  cfg.wind.turbulence.w20 = 4.953;
  cfg.controller.derivative = kind;
  random::Stream turbulence(20240602, 0, random::Purpose::turbulence);
  ChatterMeter meter(control_ratio(cfg), cfg.motor.voltage_max);
  Observer* obs[] = {&meter};
  const Outcome o = fly(cfg, testing::full(), &turbulence, obs);
  return {o.status, meter.p95(), meter.saturated_fraction()};
}

TEST(Chatter, FilteredDerivativeDoesNotChatterInTurbulence) {
  const Measured m = fly_turbulent(DerivativeKind::filtered);
  ASSERT_EQ(m.status, Status::ok);
  EXPECT_LE(m.p95, tl::kChatterJumpP95);
  EXPECT_LE(m.saturated, tl::kAirborneSaturation);
}

TEST(Chatter, RawDifferencesChatterOnTheSameFlight) {
  const Measured m = fly_turbulent(DerivativeKind::raw);
  ASSERT_EQ(m.status, Status::ok);
  EXPECT_GT(m.p95, tl::kChatterJumpP95);
  EXPECT_GT(m.saturated, tl::kAirborneSaturation);
}

}  // namespace
}  // namespace quadmc::flight
