// flight::fly_lockstep against flight::fly, bit for bit: every run's outcome (status, end time,
// steps, message) and every sample its observer sees (state, outputs, wind) equal the run flown
// alone on the scalar path, whatever its lane, the batch width, the instruction set and what the
// other lanes do (runs that diverge, time out, crash or throw beside healthy ones).
#include "quadmc/flight/lockstep.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/flight/recorder.hpp"
#include "quadmc/control/linearisation.hpp"

namespace quadmc::flight {
namespace {

using testing::Recorded;
using testing::Recorder;

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

template <class V>
bool same_all(const V& a, const V& b) {
  for (int i = 0; i < static_cast<int>(a.size()); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

// The first field that differs, or "".
std::string diff(const Recorded& a, const Recorded& b) {
  if (!same(a.t, b.t)) return "t";
  if (!same_all(a.state, b.state)) return "state";
  if (!same_all(a.position, b.position)) return "position";
  if (!same_all(a.velocity_body, b.velocity_body)) return "velocity_body";
  if (!same_all(a.velocity_inertial, b.velocity_inertial)) return "velocity_inertial";
  if (!same_all(a.euler, b.euler)) return "euler";
  if (!same_all(a.omega, b.omega)) return "omega";
  if (!same_all(a.wind, b.wind)) return "wind";
  if (!same_all(a.desired, b.desired)) return "desired";
  if (!same_all(a.w, b.w)) return "w";
  if (!same_all(a.w_cmd, b.w_cmd)) return "w_cmd";
  if (!same_all(a.current, b.current)) return "current";
  if (!same_all(a.voltage, b.voltage)) return "voltage";
  if (a.maneuvering != b.maneuvering) return "maneuvering";
  return "";
}

void expect_same_run(const Recorder& scalar, const Outcome& so, const Recorder& lane,
                     const Outcome& lo, const std::string& where) {
  EXPECT_EQ(so.status, lo.status) << where;
  EXPECT_TRUE(same(so.end_time, lo.end_time))
      << where << ": " << so.end_time << " vs " << lo.end_time;
  EXPECT_EQ(so.steps, lo.steps) << where;
  EXPECT_EQ(so.message, lo.message) << where;
  EXPECT_EQ(scalar.starts, lane.starts) << where;
  EXPECT_EQ(scalar.finishes, lane.finishes) << where;
  EXPECT_EQ(lane.outcome.status, lo.status) << where;
  if (scalar.starts && lane.starts) {
    EXPECT_EQ(diff(scalar.initial, lane.initial), "") << where;
  }
  ASSERT_EQ(scalar.samples.size(), lane.samples.size()) << where;
  for (std::size_t i = 0; i < scalar.samples.size(); ++i) {
    const std::string d = diff(scalar.samples[i], lane.samples[i]);
    ASSERT_EQ(d, "") << where << ": step " << i + 1 << " of " << scalar.samples.size();
  }
}

std::vector<Factors> all_factor_sets() {
  std::vector<Factors> v;
  for (int b = 0; b < 32; ++b)
    v.push_back({(b & 1) != 0, (b & 2) != 0, (b & 4) != 0, (b & 8) != 0, (b & 16) != 0});
  return v;
}

std::vector<Simd> levels() {
  std::vector<Simd> v;
  for (Simd s : {Simd::sse2, Simd::avx2, Simd::avx512})
    if (simd_supported(s)) v.push_back(s);
  return v;
}

// A run's set-up: factors, and what makes it fail (or not).
struct RunSpec {
  Factors factors;
  Limits limits;
  long throw_at = -1;  // the observer throws at this step
  bool reads_wind = true;
};

class Throwing : public Recorder {
 public:
  Throwing(bool wind, long at) : Recorder(wind), at_(at) {}
  void on_step(const StepSample& s) override {
    Recorder::on_step(s);
    if (static_cast<long>(samples.size()) == at_) throw std::runtime_error("observer gave up");
  }

 private:
  long at_;
};

bool stop_now(void* ctx) {
  return *static_cast<const bool*>(ctx);
}
bool g_true = true;

// Flies `specs` alone (flight::fly) and together at every level (the scalar one too) and lane
// width, runs in `order`.
// Returns the scalar outcomes' statuses (what the test covered).
std::vector<Status> check(const FlightConfig& cfg, const std::vector<RunSpec>& specs,
                          std::uint64_t seed, const std::string& what) {
  const random::Stream stream(seed, 3, random::Purpose::turbulence);
  const std::size_t n = specs.size();
  std::vector<Throwing> scalar_rec;
  scalar_rec.reserve(n);
  std::vector<Outcome> scalar_out(n);
  for (std::size_t i = 0; i < n; ++i) {
    scalar_rec.emplace_back(specs[i].reads_wind, specs[i].throw_at);
    random::Stream rng = stream;
    Observer* obs[] = {&scalar_rec[i]};
    scalar_out[i] = fly(cfg, specs[i].factors, &rng, obs, specs[i].limits);
  }
  std::mt19937 shuffle(static_cast<unsigned>(seed));
  // The scalar level too: its runs, flown one by one at width 1, share the group's draws.
  std::vector<Simd> every = levels();
  every.insert(every.begin(), Simd::scalar);
  for (const Simd level : every) {
    for (const int lanes : {1, 2, 4, 8}) {
      // The runs in another order each time: each lands in another lane among other neighbours.
      std::vector<std::size_t> order(n);
      for (std::size_t i = 0; i < n; ++i) order[i] = i;
      std::shuffle(order.begin(), order.end(), shuffle);
      std::vector<Throwing> rec;
      rec.reserve(n);
      std::vector<Observer*> obs(n);
      std::vector<LockstepRun> runs(n);
      for (std::size_t j = 0; j < n; ++j) {
        const RunSpec& sp = specs[order[j]];
        rec.emplace_back(sp.reads_wind, sp.throw_at);
        obs[j] = &rec[j];
        runs[j] = {sp.factors, std::span<Observer* const>(&obs[j], 1), sp.limits};
      }
      const std::vector<Outcome> out = fly_lockstep(cfg, runs, &stream, level, lanes);
      EXPECT_EQ(out.size(), n);
      if (out.size() != n) return {};
      for (std::size_t j = 0; j < n; ++j) {
        const std::size_t i = order[j];
        expect_same_run(scalar_rec[i], scalar_out[i], rec[j], out[j],
                        what + ", " + simd_name(level) + " x" + std::to_string(lanes) + ", run " +
                            std::to_string(i) + " in lane " + std::to_string(j % lanes));
        if (::testing::Test::HasFatalFailure()) return {};
      }
    }
  }
  std::vector<Status> st;
  for (const Outcome& o : scalar_out) st.push_back(o.status);
  return st;
}

int count(const std::vector<Status>& v, Status s) {
  return static_cast<int>(std::count(v.begin(), v.end(), s));
}

FlightConfig short_turbulent(double duration) {
  FlightConfig cfg;
  cfg.scenario.duration = duration;
  cfg.scenario.maneuver_start = std::min(cfg.scenario.maneuver_start, 0.5 * duration);
  cfg.wind.turbulence.enabled = true;
  // Below the floor (10 ft) the Dryden scales never change; the paper hovers at 1 m, so lower it
  // and every step of the climb and the manoeuvre moves them (the batch works them out anew).
  cfg.wind.turbulence.min_altitude = 0.05;
  return cfg;
}

TEST(Lockstep, EveryFactorSetEqualsTheScalarPathOnEveryWidth) {
  std::vector<RunSpec> specs;
  for (const Factors& f : all_factor_sets()) specs.push_back({f, {}, -1, specs.size() % 2 == 0});
  const auto st = check(short_turbulent(2.5), specs, 11, "32 factor sets, turbulent");
  EXPECT_EQ(count(st, Status::ok), 32);
}

TEST(Lockstep, FailingLanesDoNotDisturbTheirNeighbours) {
  const auto factors = all_factor_sets();
  std::vector<RunSpec> specs;
  for (int i = 0; i < 12; ++i) specs.push_back({factors[(7 * i) % 32], {}, -1, true});
  specs[1].limits.max_speed = 0.05;         // "diverged" at take-off
  specs[4].limits.max_distance = 0.3;       // diverged on the climb
  specs[6].limits.max_rate = 1e-3;          // diverged as soon as it rotates
  specs[7].throw_at = 700;                  // the observer throws: error
  specs[9].limits.should_stop = &stop_now;  // the caller's limit: timeout at step 500
  specs[9].limits.stop_ctx = &g_true;
  specs[9].limits.check_every = 500;
  specs[10].limits.max_speed = -1.0;  // fails at the first step
  const auto st = check(short_turbulent(2.0), specs, 12, "failing lanes");
  EXPECT_EQ(count(st, Status::diverged), 4);
  EXPECT_EQ(count(st, Status::error), 1);
  EXPECT_EQ(count(st, Status::timeout), 1);
  EXPECT_EQ(count(st, Status::ok), 6);
}

TEST(Lockstep, LanesFailingAtDifferentTimesFlyAsAlone) {
  // A controller far too slow: the runs tilt over or diverge, each at its own step, with limits
  // that never stop them beside the default ones; a stopped lane goes on being computed (reset to
  // rest) next to the lanes still flying.
  FlightConfig cfg = short_turbulent(6.0);
  cfg.controller.rate_hz = 4.0;
  std::vector<RunSpec> specs;
  Limits loose;
  loose.max_speed = loose.max_rate = loose.max_distance = 1e300;
  for (const Factors& f : all_factor_sets()) specs.push_back({f, loose, -1, true});
  specs[3].limits = {};
  specs.resize(12);
  const std::vector<Status> st = check(cfg, specs, 13, "unstable controller, no limits");
  EXPECT_EQ(count(st, Status::ok), 0);
  // And the steps at which they stopped differ (checked on the scalar path).
  std::vector<long> steps;
  for (const RunSpec& sp : specs) {
    random::Stream rng(13, 3, random::Purpose::turbulence);
    steps.push_back(fly(cfg, sp.factors, &rng, {}, sp.limits).steps);
  }
  std::sort(steps.begin(), steps.end());
  EXPECT_GE(std::unique(steps.begin(), steps.end()) - steps.begin(), 3);
}

// A group's batches share its turbulence draws (the first batch draws, the later ones read):
// here every lane of the first batch fails at take-off, so the next batch draws the rest of the
// flight from the group's stream, and each run still draws what it draws flown alone.
TEST(Lockstep, LaterBatchesOfAGroupDrawOnWhereTheFirstStopped) {
  const FlightConfig cfg = short_turbulent(2.0);
  const random::Stream stream(21, 3, random::Purpose::turbulence);
  for (const Simd level : levels()) {
    for (const int lanes : {2, 4}) {
      const std::size_t n = 2 * static_cast<std::size_t>(lanes) + 1;
      std::vector<RunSpec> specs(n);
      for (std::size_t i = 0; i < n; ++i) specs[i].factors = all_factor_sets()[(5 * i) % 32];
      for (int i = 0; i < lanes; ++i) specs[i].limits.max_speed = 0.05;  // the first batch
      std::vector<Throwing> scalar_rec, rec;
      scalar_rec.reserve(n);
      rec.reserve(n);
      std::vector<Outcome> scalar_out(n);
      std::vector<Observer*> obs(n);
      std::vector<LockstepRun> runs(n);
      for (std::size_t i = 0; i < n; ++i) {
        scalar_rec.emplace_back(true, -1);
        random::Stream rng = stream;
        Observer* o[] = {&scalar_rec[i]};
        scalar_out[i] = fly(cfg, specs[i].factors, &rng, o, specs[i].limits);
        rec.emplace_back(true, -1);
        obs[i] = &rec[i];
        runs[i] = {specs[i].factors, std::span<Observer* const>(&obs[i], 1), specs[i].limits};
      }
      const std::vector<Outcome> out = fly_lockstep(cfg, runs, &stream, level, lanes);
      ASSERT_EQ(out.size(), n);
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(scalar_out[i].status,
                  i < static_cast<std::size_t>(lanes) ? Status::diverged : Status::ok);
        expect_same_run(scalar_rec[i], scalar_out[i], rec[i], out[i],
                        std::string(simd_name(level)) + " x" + std::to_string(lanes) + ", run " +
                            std::to_string(i));
        if (::testing::Test::HasFatalFailure()) return;
      }
    }
  }
}

TEST(Lockstep, GroundedIdealMotorsAndCalmAirToo) {
  std::vector<RunSpec> specs;
  for (const Factors& f : all_factor_sets()) specs.push_back({f, {}, -1, true});
  specs.resize(10);
  FlightConfig heavy = short_turbulent(1.0);
  heavy.vehicle.mass = 40.0;  // thrust never exceeds the weight: grounded
  EXPECT_EQ(count(check(heavy, specs, 14, "grounded"), Status::grounded), 10);
  FlightConfig ideal = short_turbulent(2.0);
  ideal.motor.model = MotorModel::ideal;
  check(ideal, specs, 15, "ideal motors");
  FlightConfig calm;
  calm.scenario.duration = 5.5;  // no turbulence, the paper's gusts and manoeuvre
  check(calm, specs, 16, "no turbulence");
  // Held on the ground with rotors that differ: the rotor speed limit below the hover speed,
  // and a yaw error so large that two rotors are commanded below it. Their torques turn the
  // kernel's step, the ground puts the rest pose back, and the controller and the sample must
  // read the rest pose's Euler angles, not the step's.
  FlightConfig pinned = calm;
  pinned.scenario.duration = 1.0;
  pinned.scenario.desired_yaw = 3.0;
  pinned.controller.max_rotor_speed = 0.95 * control::linearise_hover(pinned.vehicle).hover_speed;
  EXPECT_EQ(count(check(pinned, specs, 19, "grounded, rotors apart"), Status::grounded), 10);
  FlightConfig raw = calm;
  raw.controller.derivative = DerivativeKind::raw;
  raw.motor.speed_feedforward = false;
  raw.motor.speed_kd = 1e-3;
  check(raw, specs, 17, "raw derivative, no feed-forward, speed kd");
}

TEST(Lockstep, AConfigurationErrorFailsEveryRunAsAlone) {
  FlightConfig bad = short_turbulent(1.0);
  bad.controller.rate_hz = 300.0;  // 1 / (rate dt) is not a whole number
  std::vector<RunSpec> specs(3);
  check(bad, specs, 18, "bad control rate");
  // Turbulence on but no stream: every run says so.
  std::vector<LockstepRun> runs(2);
  const auto out = fly_lockstep(short_turbulent(1.0), runs, nullptr, Simd::sse2, 2);
  for (const Outcome& o : out) {
    EXPECT_EQ(o.status, Status::error);
    EXPECT_NE(o.message.find("no turbulence stream"), std::string::npos) << o.message;
  }
}

// Several configurations (the samples of a study) in one call: their runs share batches (lanes
// of different vehicles, winds and turbulence streams side by side), a configuration that does
// not fit the batch (another control rate) ends it early, one that cannot be flown fails alone
// and a dopri5 one flies one by one; every run equals flight::fly alone.
TEST(Lockstep, GroupsOfSeveralConfigurationsShareBatchesAndEachRunFliesAsAlone) {
  struct GroupSpec {
    FlightConfig cfg;
    std::vector<RunSpec> runs;
    random::Stream stream;
  };
  const auto factors = all_factor_sets();
  std::vector<GroupSpec> gs;
  for (int g = 0; g < 7; ++g) {
    FlightConfig cfg = short_turbulent(1.5);
    cfg.vehicle.mass *= 1.0 + 0.05 * g;
    cfg.vehicle.inertia.Iyy *= 1.0 + 0.1 * g;
    cfg.wind.direction = 0.5 * g;
    cfg.wind.profile_exponent = 0.1 + 0.03 * g;
    cfg.wind.gusts[0].peak = 1.0 + 0.4 * g;
    cfg.wind.turbulence.w20 = 5.0 + g;
    std::vector<RunSpec> runs;
    for (int i = 0; i < 1 + g % 3; ++i)
      runs.push_back({factors[(5 * g + 3 * i) % 32], {}, -1, true});
    gs.push_back({cfg, runs, random::Stream(40 + g, g, random::Purpose::turbulence)});
  }
  gs[1].runs[1].limits.max_distance = 0.3;  // fails on the climb beside other samples' lanes
  gs[5].runs[0].throw_at = 300;             // a reference whose observer throws
  gs[3].cfg.controller.rate_hz = 50.0;      // another control instant: its own batch
  gs[4].cfg.controller.rate_hz = 300.0;     // cannot be flown: every run fails, the rest fly
  gs[6].cfg.integrator.kind = IntegratorKind::dopri5;  // one by one

  std::vector<std::vector<Throwing>> scalar_rec(gs.size());
  std::vector<std::vector<Outcome>> scalar_out(gs.size());
  for (std::size_t g = 0; g < gs.size(); ++g) {
    scalar_rec[g].reserve(gs[g].runs.size());
    for (const RunSpec& sp : gs[g].runs) {
      scalar_rec[g].emplace_back(sp.reads_wind, sp.throw_at);
      random::Stream rng = gs[g].stream;
      Observer* obs[] = {&scalar_rec[g].back()};
      scalar_out[g].push_back(fly(gs[g].cfg, sp.factors, &rng, obs, sp.limits));
    }
  }
  EXPECT_EQ(scalar_out[1][1].status, Status::diverged);
  EXPECT_EQ(scalar_out[4][0].status, Status::error);
  EXPECT_EQ(scalar_out[5][0].status, Status::error);
  for (const Simd level : levels()) {
    for (const int lanes : {2, 4, 8}) {
      std::vector<std::vector<Throwing>> rec(gs.size());
      std::vector<std::vector<Observer*>> obs(gs.size());
      std::vector<std::vector<LockstepRun>> runs(gs.size());
      std::vector<LockstepGroup> groups;
      for (std::size_t g = 0; g < gs.size(); ++g) {
        rec[g].reserve(gs[g].runs.size());
        obs[g].resize(gs[g].runs.size());
        for (std::size_t i = 0; i < gs[g].runs.size(); ++i) {
          const RunSpec& sp = gs[g].runs[i];
          rec[g].emplace_back(sp.reads_wind, sp.throw_at);
          obs[g][i] = &rec[g][i];
          runs[g].push_back({sp.factors, std::span<Observer* const>(&obs[g][i], 1), sp.limits});
        }
        groups.push_back({&gs[g].cfg, runs[g], &gs[g].stream});
      }
      const auto out = fly_lockstep(groups, level, lanes);
      ASSERT_EQ(out.size(), gs.size());
      int shared = 0;  // runs whose batch held runs of another group
      for (std::size_t g = 0; g < gs.size(); ++g) {
        ASSERT_EQ(out[g].size(), gs[g].runs.size());
        for (std::size_t i = 0; i < out[g].size(); ++i) {
          expect_same_run(scalar_rec[g][i], scalar_out[g][i], rec[g][i], out[g][i],
                          std::string(simd_name(level)) + " x" + std::to_string(lanes) +
                              ", group " + std::to_string(g) + ", run " + std::to_string(i));
          if (::testing::Test::HasFatalFailure()) return;
          shared += out[g][i].batch_runs > static_cast<int>(out[g].size()) ? 1 : 0;
        }
      }
      EXPECT_GT(shared, 0) << simd_name(level) << " x" << lanes;
      EXPECT_EQ(out[3][0].batch_runs, 1);  // alone: no other group fits its control rate
      EXPECT_EQ(out[6][0].batch_runs, 1);  // dopri5
    }
  }
}

TEST(Lockstep, SimdLevelsParseAndTheChosenOneRuns) {
  EXPECT_EQ(parse_simd("scalar"), Simd::scalar);
  EXPECT_EQ(parse_simd("avx512"), Simd::avx512);
  EXPECT_THROW(parse_simd("neon"), std::invalid_argument);
  EXPECT_TRUE(simd_supported(Simd::sse2));
  EXPECT_TRUE(simd_supported(simd_level()));
  EXPECT_EQ(simd_lanes(Simd::avx512), 8);
  FlightConfig dopri;
  dopri.integrator.kind = IntegratorKind::dopri5;
  EXPECT_EQ(lockstep_lanes(dopri, Simd::avx2), 1);  // flown one by one
  EXPECT_EQ(lockstep_lanes(FlightConfig{}, Simd::scalar), 1);
}

}  // namespace
}  // namespace quadmc::flight
