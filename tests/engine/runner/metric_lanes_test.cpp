// The metrics' lanes (metric_lanes.hpp), which a lockstep batch observes at once, give every
// lane's accumulator, bit for bit, what it accumulates fed one sample at a time: at widths 2, 4
// and 8, on random signals that cross every window and control period, with references that
// match, stop short, carry a wrong time or are absent, yaw differences beyond pi, motors at
// their voltage limits, and lanes released (stopped) at different steps. The shipped studies'
// lockstep tests check the same in real flights (sample_flight_lockstep_test.cpp); these reach
// the edge cases a flight rarely does.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "quadmc/flight/flight.hpp"
#include "quadmc/model/state.hpp"
#include "quadmc/runner/metrics.hpp"

namespace quadmc::runner {
namespace {

namespace idx = model::idx;
using flight::Outcome;
using flight::Status;
using flight::StepSample;

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

FlightConfig config() {
  FlightConfig cfg;
  cfg.integrator.dt = 0.01;
  cfg.controller.rate_hz = 20.0;  // 5 integrator steps per control update
  cfg.scenario.maneuver_start = 0.3;
  cfg.metrics.window_start = 0.05;
  cfg.metrics.hover_window_start = 0.1;
  cfg.metrics.maneuver_skip = 0.1;
  return cfg;
}

constexpr int kSteps = 60;  // t = 0 .. 0.6 s

// One lane's signals at one step, and its StepSample as fill_sample would fill it.
struct Signal {
  model::StateVector x;
  Eigen::Vector3d velocity_inertial, euler, desired;
  RotorArray cmd, voltage, current;

  StepSample sample(const FlightConfig& cfg, double t) const {
    StepSample s;
    s.t = t;
    s.state = &x;
    s.position = model::position(x);
    s.velocity_body = model::velocity_body(x);
    s.velocity_inertial = velocity_inertial;
    s.euler = euler;
    s.omega_body = model::omega_body(x);
    s.rotor_speed = model::rotor_speeds(x);
    s.rotor_speed_cmd = cmd;
    s.motor_current = current;
    s.motor_voltage = voltage;
    s.desired_velocity = desired;
    s.maneuvering = t >= cfg.scenario.maneuver_start;
    for (double v : voltage)
      s.voltage_saturated += (v <= 0.0 || v >= cfg.motor.voltage_max) ? 1 : 0;
    return s;
  }
};

Signal random_signal(std::mt19937_64& g, const FlightConfig& cfg, const Signal* held, int step) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Signal s;
  for (int i = 0; i < idx::size; ++i) s.x[i] = u(g);
  for (int r = 0; r < 4; ++r) s.x[idx::rotor_speed + r] = 400.0 + 50.0 * u(g);
  for (int i = 0; i < 3; ++i) {
    s.velocity_inertial[i] = u(g);
    s.euler[i] = 0.3 * u(g);
    s.desired[i] = u(g);
  }
  s.euler[2] = 2.0 * u(g);  // yaw differences beyond pi, both ways
  for (int r = 0; r < 4; ++r) {
    // The command holds over each control period, as the flight's does.
    s.cmd[r] = held && step % 5 != 1 ? held->cmd[r] : 400.0 + 50.0 * u(g);
    const double pick = u(g);
    s.voltage[r] = pick < -1.6 ? 0.0 : pick > 1.6 ? cfg.motor.voltage_max : 5.0 + u(g);
    s.current[r] = 3.0 * u(g);
  }
  return s;
}

// What a lane's reference looks like.
enum class Ref { none, full, short_track, wrong_time };

void check_width(int B, std::uint64_t seed) {
  const FlightConfig cfg = config();
  const double dt = cfg.integrator.dt;
  std::mt19937_64 g(seed);
  std::vector<std::vector<Signal>> sig(B);  // [lane][step]
  for (int l = 0; l < B; ++l)
    for (int i = 0; i <= kSteps; ++i)
      sig[l].push_back(random_signal(g, cfg, i ? &sig[l][i - 1] : nullptr, i));
  // The references: tracks of other random signals.
  std::vector<Ref> kind(B);
  std::vector<ReferenceTrack> track(B);
  std::vector<int> stop_at(B);  // the last step a lane is observed at (kSteps: flies on)
  for (int l = 0; l < B; ++l) {
    kind[l] = static_cast<Ref>((l + seed) % 4);
    stop_at[l] = l % 3 == 2 ? 7 + 11 * l : kSteps;
    if (stop_at[l] > kSteps) stop_at[l] = kSteps;
    if (kind[l] == Ref::none) continue;
    const int rows = kind[l] == Ref::short_track ? kSteps / 2 : kSteps + 1;
    for (int i = 0; i < rows; ++i) {
      const Signal r = random_signal(g, cfg, nullptr, i);
      StepSample s = r.sample(cfg, i * dt);
      if (kind[l] == Ref::wrong_time && i == 17) s.t += 1e-12;
      track[l].push(s);
    }
  }
  std::vector<std::unique_ptr<MetricsAccumulator>> alone, lanes;
  std::vector<flight::Observer*> observed(B);
  for (int l = 0; l < B; ++l) {
    const ReferenceTrack* ref = kind[l] == Ref::none ? nullptr : &track[l];
    alone.push_back(std::make_unique<MetricsAccumulator>(cfg, ref));
    lanes.push_back(std::make_unique<MetricsAccumulator>(cfg, ref));
    const StepSample s0 = sig[l][0].sample(cfg, 0.0);
    alone[l]->on_start(s0);
    lanes[l]->on_start(s0);  // the batch starts each lane's observers one by one
    observed[l] = lanes[l].get();
  }
  ASSERT_EQ(lanes[0]->lane_kind(), alone[0]->lane_kind());
  const std::unique_ptr<flight::LaneObservers> batch =
      lanes[0]->observe_lanes(std::span<flight::Observer* const>(observed));
  ASSERT_TRUE(batch);

  std::vector<double> state(idx::size * B), vin(3 * B), euler(3 * B), desired(3 * B);
  std::vector<double> cmd(4 * B), voltage(4 * B), current(4 * B);
  std::unique_ptr<bool[]> maneuvering(new bool[B]);
  std::vector<int> saturated(B);
  for (int i = 1; i <= kSteps; ++i) {
    const double t = i * dt;
    for (int l = 0; l < B; ++l) {
      const Signal& s = sig[l][i];
      const StepSample one = s.sample(cfg, t);
      if (i <= stop_at[l]) alone[l]->on_step(one);
      for (int q = 0; q < idx::size; ++q) state[q * B + l] = s.x[q];
      for (int a = 0; a < 3; ++a) {
        vin[a * B + l] = s.velocity_inertial[a];
        euler[a * B + l] = s.euler[a];
        desired[a * B + l] = s.desired[a];
      }
      for (int r = 0; r < 4; ++r) {
        cmd[r * B + l] = s.cmd[r];
        voltage[r * B + l] = s.voltage[r];
        current[r * B + l] = s.current[r];
      }
      maneuvering[l] = one.maneuvering;
      saturated[l] = one.voltage_saturated;
    }
    const flight::LaneStep step{B,
                                t,
                                state.data(),
                                vin.data(),
                                euler.data(),
                                cmd.data(),
                                voltage.data(),
                                current.data(),
                                desired.data(),
                                maneuvering.get(),
                                saturated.data()};
    batch->on_step(step);
    for (int l = 0; l < B; ++l)
      if (i == stop_at[l] && stop_at[l] < kSteps) batch->release(l);
  }
  for (int l = 0; l < B; ++l)
    if (stop_at[l] == kSteps) batch->release(l);

  for (int l = 0; l < B; ++l) {
    Outcome out;
    out.status = stop_at[l] < kSteps ? Status::diverged : Status::ok;
    out.end_time = stop_at[l] * dt;
    // A reference of another length is not "ok" (finish refuses to difference it).
    const Status ref = kind[l] == Ref::short_track ? Status::diverged : Status::ok;
    const MetricValues a = alone[l]->finish(out, ref), b = lanes[l]->finish(out, ref);
    for (std::size_t m = 0; m < kMetricCount; ++m)
      EXPECT_TRUE(same(a[m], b[m]))
          << "width " << B << ", seed " << seed << ", lane " << l << " (reference "
          << static_cast<int>(kind[l]) << ", stops at " << stop_at[l] << "), "
          << metric_specs()[m].name << ": " << a[m] << " vs " << b[m];
  }
}

TEST(MetricLanes, EveryLaneEqualsItsAccumulatorFedOneSampleAtATime) {
  for (const int B : {2, 4, 8})
    for (std::uint64_t seed = 0; seed < 6; ++seed) check_width(B, seed);
}

TEST(MetricLanes, OnlyTheRunnersAccumulatorIsALaneObserver) {
  const FlightConfig cfg = config();
  MetricsAccumulator m(cfg, nullptr);
  ReferenceTrack track;
  ReferenceRecorder recorder(track);
  EXPECT_NE(m.lane_kind(), nullptr);
  EXPECT_EQ(recorder.lane_kind(), nullptr);  // it records samples one by one
  flight::Observer* three[3] = {&m, &m, &m};
  EXPECT_EQ(m.observe_lanes(three), nullptr);  // no batch is 3 wide
}

}  // namespace
}  // namespace quadmc::runner
