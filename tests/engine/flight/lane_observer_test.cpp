// Lane observers (quadmc/flight/lane_observer.hpp): a lockstep batch hands them, after every
// step, exactly the values flight::fly's StepSample holds for each lane (state, inertial velocity,
// Euler angles, command, motor outputs, desired velocity, phase, saturation), at exactly the
// steps flight::fly shows that run (a run that diverges, times out, throws or fails in its
// controller included), and releases each lane once, after the last step it saw; observers of no
// step (reads_steps) are never handed a sample.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/lockstep.hpp"

namespace quadmc::flight {
namespace {

namespace idx = model::idx;

// t, state, v_inertial, euler, command, voltages, currents, desired, maneuvering, saturated.
constexpr std::size_t kRow = 1 + idx::size + 3 + 3 + 4 + 4 + 4 + 3 + 2;
using Row = std::array<double, kRow>;

bool same_rows(const std::vector<Row>& a, const std::vector<Row>& b, std::string& where) {
  if (a.size() != b.size()) {
    where = std::to_string(a.size()) + " rows vs " + std::to_string(b.size());
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a[i].data(), b[i].data(), sizeof(Row)) != 0) {
      where = "row " + std::to_string(i);
      return false;
    }
  return true;
}

Row row_of(const StepSample& s) {
  Row r{};
  std::size_t k = 0;
  r[k++] = s.t;
  for (int i = 0; i < idx::size; ++i) r[k++] = (*s.state)[i];
  for (int i = 0; i < 3; ++i) r[k++] = s.velocity_inertial[i];
  for (int i = 0; i < 3; ++i) r[k++] = s.euler[i];
  for (int i = 0; i < 4; ++i) r[k++] = s.rotor_speed_cmd[i];
  for (int i = 0; i < 4; ++i) r[k++] = s.motor_voltage[i];
  for (int i = 0; i < 4; ++i) r[k++] = s.motor_current[i];
  for (int i = 0; i < 3; ++i) r[k++] = s.desired_velocity[i];
  r[k++] = s.maneuvering ? 1.0 : 0.0;
  r[k++] = s.voltage_saturated;
  return r;
}

Row row_of(const LaneStep& s, int l) {
  const int B = s.lanes;
  Row r{};
  std::size_t k = 0;
  r[k++] = s.t;
  for (int i = 0; i < idx::size; ++i) r[k++] = s.state[i * B + l];
  for (int i = 0; i < 3; ++i) r[k++] = s.velocity_inertial[i * B + l];
  for (int i = 0; i < 3; ++i) r[k++] = s.euler[i * B + l];
  for (int i = 0; i < 4; ++i) r[k++] = s.rotor_speed_cmd[i * B + l];
  for (int i = 0; i < 4; ++i) r[k++] = s.motor_voltage[i * B + l];
  for (int i = 0; i < 4; ++i) r[k++] = s.motor_current[i * B + l];
  for (int i = 0; i < 3; ++i) r[k++] = s.desired_velocity[i * B + l];
  r[k++] = s.maneuvering[l] ? 1.0 : 0.0;
  r[k++] = s.voltage_saturated[l];
  return r;
}

constexpr char kKind = 0;

// Records the rows it sees: one sample at a time on the scalar path, from the batch's arrays in
// lockstep.
class LaneRecorder final : public Observer {
 public:
  void on_start(const StepSample& s) override { rows = {row_of(s)}; }
  void on_step(const StepSample& s) override { rows.push_back(row_of(s)); }
  bool reads_wind() const override { return false; }
  const void* lane_kind() const override { return &kKind; }
  std::unique_ptr<LaneObservers> observe_lanes(std::span<Observer* const> lanes) const override;

  std::vector<Row> rows;
  int released = 0;
};

class Lanes final : public LaneObservers {
 public:
  explicit Lanes(std::span<Observer* const> lanes) {
    for (Observer* o : lanes) rec_.push_back(static_cast<LaneRecorder*>(o));
  }
  void on_step(const LaneStep& s) override {
    EXPECT_EQ(s.lanes, static_cast<int>(rec_.size()));
    for (int l = 0; l < s.lanes; ++l)
      if (rec_[l]) rec_[l]->rows.push_back(row_of(s, l));
  }
  void release(int l) override {
    ASSERT_TRUE(rec_[l]) << "lane " << l << " released twice or never observed";
    ++rec_[l]->released;
    rec_[l] = nullptr;
  }

 private:
  std::vector<LaneRecorder*> rec_;
};

std::unique_ptr<LaneObservers> LaneRecorder::observe_lanes(std::span<Observer* const> lanes) const {
  return std::make_unique<Lanes>(lanes);
}

// Throws at its n-th sample; and an observer of no step (any sample handed to it fails).
class Throwing final : public Observer {
 public:
  explicit Throwing(long at) : at_(at) {}
  void on_step(const StepSample&) override {
    if (++seen_ == at_) throw std::runtime_error("observer gave up");
  }
  bool reads_wind() const override { return false; }

 private:
  long at_, seen_ = 0;
};
class Stepless final : public Observer {
 public:
  void on_step(const StepSample&) override { ++handed; }
  bool reads_steps() const override { return false; }
  bool reads_wind() const override { return false; }
  int handed = 0;
};

struct Spec {
  Factors factors;
  Limits limits;
  long throw_at = -1;
};

bool stop_now(void*) {
  return true;
}

void check(const FlightConfig& cfg, const std::vector<Spec>& specs, const std::string& what) {
  const random::Stream stream(5, 1, random::Purpose::turbulence);
  const std::size_t n = specs.size();
  std::vector<LaneRecorder> alone(n);
  std::vector<Outcome> alone_out(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Only a run that throws has an observer of samples one by one: the others' lanes are read
    // from the batch's arrays alone (no state copied out for a sample).
    Throwing thrower(specs[i].throw_at);
    Observer* obs[] = {&alone[i], &thrower};
    random::Stream rng = stream;
    alone_out[i] =
        fly(cfg, specs[i].factors, &rng,
            std::span<Observer* const>(obs, specs[i].throw_at >= 0 ? 2 : 1), specs[i].limits);
  }
  for (const Simd level : {Simd::sse2, Simd::avx2, Simd::avx512}) {
    if (!simd_supported(level)) continue;
    for (const int lanes : {2, 4, 8}) {
      std::vector<LaneRecorder> rec(n);
      std::vector<Throwing> throwers;
      std::vector<Stepless> stepless(n);
      throwers.reserve(n);
      std::vector<std::array<Observer*, 3>> obs(n);
      std::vector<LockstepRun> runs(n);
      for (std::size_t i = 0; i < n; ++i) {
        throwers.emplace_back(specs[i].throw_at);
        obs[i] = {&stepless[i], &rec[i], &throwers[i]};
        runs[i] = {specs[i].factors,
                   std::span<Observer* const>(obs[i].data(), specs[i].throw_at >= 0 ? 3 : 2),
                   specs[i].limits};
      }
      const std::vector<Outcome> out = fly_lockstep(cfg, runs, &stream, level, lanes);
      for (std::size_t i = 0; i < n; ++i) {
        const std::string w = what + ", " + simd_name(level) + " x" + std::to_string(lanes) +
                              ", run " + std::to_string(i);
        EXPECT_EQ(out[i].status, alone_out[i].status) << w;
        EXPECT_EQ(out[i].steps, alone_out[i].steps) << w;
        EXPECT_EQ(out[i].message, alone_out[i].message) << w;
        std::string where;
        EXPECT_TRUE(same_rows(rec[i].rows, alone[i].rows, where)) << w << ": " << where;
        EXPECT_EQ(rec[i].released, 1) << w;
        EXPECT_EQ(stepless[i].handed, 0) << w;
      }
    }
  }
}

FlightConfig short_turbulent(double duration) {
  FlightConfig cfg;
  cfg.scenario.duration = duration;
  cfg.scenario.maneuver_start = 0.5 * duration;
  cfg.wind.turbulence.enabled = true;
  return cfg;
}

TEST(LaneObservers, SeeWhatEachRunsSampleHoldsAtEveryStepItFlies) {
  std::vector<Spec> specs;
  const Factors full{true, true, true, true, false};
  for (int i = 0; i < 11; ++i) specs.push_back({i % 2 ? full : Factors{}, {}, -1});
  specs[1].limits.max_speed = 0.05;         // diverged at take-off
  specs[3].limits.max_distance = 0.3;       // diverged on the climb
  specs[4].throw_at = 700;                  // another observer of the run throws: error
  specs[6].limits.should_stop = &stop_now;  // the caller's limit: timeout at step 500
  specs[6].limits.check_every = 500;
  specs[8].limits.max_speed = -1.0;  // fails at the first step
  check(short_turbulent(2.0), specs, "failing lanes");
}

TEST(LaneObservers, RunsStoppingEachAtItsOwnStepAreObservedToTheirLast) {
  // A controller far too slow: the runs tilt over or diverge, each at its own step.
  FlightConfig cfg = short_turbulent(3.0);
  cfg.controller.rate_hz = 4.0;
  std::vector<Spec> specs;
  for (int i = 0; i < 9; ++i)
    specs.push_back({Factors{i % 2 == 0, i % 3 == 0, true, true, false}, {}, -1});
  check(cfg, specs, "unstable controller");
}

TEST(LaneObservers, GroundedLanesSeeTheirHeldState) {
  // Too heavy to lift off, with rotors apart (a rotor speed limit below the hover speed and a
  // large yaw error): the kernel's step moves the body, the ground puts the rest pose back.
  FlightConfig cfg = short_turbulent(1.0);
  cfg.vehicle.mass = 40.0;
  cfg.scenario.desired_yaw = 3.0;
  std::vector<Spec> specs;
  for (int i = 0; i < 5; ++i)
    specs.push_back({Factors{i % 2 == 0, true, i > 2, true, false}, {}, -1});
  check(cfg, specs, "grounded");
  cfg.motor.model = MotorModel::ideal;
  check(cfg, specs, "grounded, ideal motors");
}

}  // namespace
}  // namespace quadmc::flight
