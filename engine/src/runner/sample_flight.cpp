#include "quadmc/runner/sample_flight.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <limits>

#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/random/stream.hpp"

namespace quadmc::runner {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct StopContext {
  std::chrono::steady_clock::time_point deadline;
  const std::atomic<bool>* interrupt;
};

// A run's clock: its wall-time deadline starts when the run does (on_start: its batch starts
// flying), and its span is kept for wall_time_s.
struct RunClock final : flight::Observer {
  RunClock(double limit_s, const std::atomic<bool>* interrupt) : limit(limit_s) {
    stop.interrupt = interrupt;
    stop.deadline = std::chrono::steady_clock::time_point::max();
    start = end = std::chrono::steady_clock::now();  // a run that never starts took no time
  }
  void on_start(const flight::StepSample&) override {
    start = std::chrono::steady_clock::now();
    stop.deadline = wall_deadline(start, limit);
  }
  void on_step(const flight::StepSample&) override {}
  void on_finish(const flight::Outcome&) override { end = std::chrono::steady_clock::now(); }
  bool reads_wind() const override { return false; }
  double seconds() const { return std::chrono::duration<double>(end - start).count(); }

  double limit;
  StopContext stop{};
  std::chrono::steady_clock::time_point start{}, end{};
};

bool should_stop(void* ctx) {
  const auto* c = static_cast<const StopContext*>(ctx);
  if (c->interrupt && c->interrupt->load(std::memory_order_relaxed)) return true;
  return std::chrono::steady_clock::now() > c->deadline;
}

void put3(io::Signal& s, const Eigen::Vector3d& v) {
  s.data.insert(s.data.end(), {v.x(), v.y(), v.z()});
}
void put4(io::Signal& s, const RotorArray& v) {
  s.data.insert(s.data.end(), v.begin(), v.end());
}

}  // namespace

TrajectoryRecorder::TrajectoryRecorder(int decimation)
    : decimation_(decimation < 1 ? 1 : decimation) {
  signals_ = {{"t", "s", 1, {}},
              {"position", "m", 3, {}},
              {"velocity_body", "m/s", 3, {}},
              {"euler", "rad", 3, {}},
              {"omega_body", "rad/s", 3, {}},
              {"rotor_speed", "rad/s", 4, {}},
              {"rotor_speed_cmd", "rad/s", 4, {}},
              {"motor_current", "A", 4, {}},
              {"motor_voltage", "V", 4, {}},
              {"wind_inertial", "m/s", 3, {}},
              {"desired_velocity", "m/s", 3, {}},
              {"velocity_inertial", "m/s", 3, {}}};
}

void TrajectoryRecorder::keep(const flight::StepSample& s) {
  signals_[0].data.push_back(s.t);
  put3(signals_[1], s.position);
  put3(signals_[2], s.velocity_body);
  put3(signals_[3], s.euler);
  put3(signals_[4], s.omega_body);
  put4(signals_[5], s.rotor_speed);
  put4(signals_[6], s.rotor_speed_cmd);
  put4(signals_[7], s.motor_current);
  put4(signals_[8], s.motor_voltage);
  put3(signals_[9], s.wind_inertial);
  put3(signals_[10], s.desired_velocity);
  put3(signals_[11], s.velocity_inertial);  // beside desired_velocity: the same frame
}

void TrajectoryRecorder::on_start(const flight::StepSample& s) {
  for (auto& sig : signals_) sig.data.clear();
  index_ = 0;
  keep(s);
  last_kept_ = true;
}

void TrajectoryRecorder::on_step(const flight::StepSample& s) {
  ++index_;
  last_kept_ = index_ % decimation_ == 0;
  if (last_kept_)
    keep(s);
  else {
    last_ = s;
    last_.state = nullptr;  // only the copied fields are used
  }
}

void TrajectoryRecorder::on_finish(const flight::Outcome&) {
  if (!last_kept_) keep(last_);  // the end of the flight is always kept
  last_kept_ = true;
}

io::Trajectory TrajectoryRecorder::take(const std::string& variant, const Factors& factors) {
  io::Trajectory t{variant, factors, std::move(signals_)};
  signals_ = t.signals;
  for (auto& sig : signals_) sig.data.clear();
  return t;
}

std::optional<io::SampleRows> fly_sample(const study::Study& s, std::uint64_t sample,
                                         const SampleOptions& options, SampleScratch& scratch) {
  const std::size_t V = s.variants.size();
  const std::size_t ref = s.reference_variant;
  io::SampleRows rows;
  rows.sample = sample;
  rows.runs.resize(V);
  for (auto& r : rows.runs) {
    r.status = io::kStatusNotRun;
    r.metrics.assign(kMetricCount, kNaN);
  }
  std::vector<bool> wanted =
      options.variants.empty() ? std::vector<bool>(V, true) : options.variants;
  bool any = false;
  for (std::size_t v = 0; v < V; ++v) any = any || wanted[v];
  if (!any) return rows;
  wanted[ref] = true;  // the difference metrics need it

  FlightConfig cfg;
  try {
    cfg = study::config_for_sample(s, sample);
  } catch (const std::exception& e) {
    for (std::size_t v = 0; v < V; ++v)
      if (wanted[v]) {
        rows.runs[v].status = static_cast<std::int32_t>(flight::Status::error);
        rows.runs[v].wall_time_s = 0.0;
        rows.runs[v].message = std::string("configuration: ") + e.what();
      }
    return rows;
  }
  const double steps = cfg.scenario.duration / cfg.integrator.dt;
  if (std::isfinite(steps) && steps > 0 && steps < 1e9)
    scratch.reference.reserve(static_cast<std::size_t>(steps) + 2);

  std::vector<std::size_t> order{ref};
  for (std::size_t v = 0; v < V; ++v)
    if (v != ref && wanted[v]) order.push_back(v);

  // Every run's observers and limits, then all flown together (flight::fly_lockstep: in lockstep
  // batches, or one by one on the scalar path), the reference first in the first batch.
  const std::size_t n = order.size();
  std::deque<MetricsAccumulator> metrics;
  std::deque<TrajectoryRecorder> trajectory;
  std::vector<std::vector<flight::Observer*>> observers(n);
  std::deque<RunClock> clocks;
  std::vector<flight::LockstepRun> runs(n);
  ReferenceRecorder recorder(scratch.reference);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t v = order[i];
    metrics.emplace_back(cfg, v == ref ? nullptr : &scratch.reference);
    trajectory.emplace_back(options.decimation);
    clocks.emplace_back(options.run_time_limit_s, options.interrupt);
    observers[i].push_back(&clocks.back());
    observers[i].push_back(&metrics.back());
    if (v == ref) observers[i].push_back(&recorder);
    if (options.keep_trajectories) observers[i].push_back(&trajectory.back());
    runs[i].factors = s.variants[v].factors;
    runs[i].observers = observers[i];
    runs[i].limits.should_stop = &should_stop;
    runs[i].limits.stop_ctx = &clocks.back().stop;
  }
  const flight::Simd simd = options.simd ? *options.simd : flight::simd_level();
  const random::Stream turbulence(s.seed, sample, random::Purpose::turbulence);
  std::vector<flight::Outcome> outcomes = flight::fly_lockstep(cfg, runs, &turbulence, simd);
  if (options.interrupt && options.interrupt->load()) return std::nullopt;
  // Wall time: a batch's span shared equally by the runs flown in it.
  const std::size_t lanes = static_cast<std::size_t>(flight::lockstep_lanes(cfg, simd));

  const flight::Status ref_status = outcomes[0].status;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t v = order[i];
    flight::Outcome& outcome = outcomes[i];
    if (outcome.status == flight::Status::timeout) {  // the runner's limit: say which
      char buf[128];
      std::snprintf(buf, sizeof buf, "wall-time limit of %g s passed at t = %g s",
                    options.run_time_limit_s, outcome.end_time);
      outcome.message = buf;
    }
    const MetricValues m = metrics[i].finish(outcome, ref_status);
    auto& row = rows.runs[v];
    row.status = static_cast<std::int32_t>(outcome.status);
    const std::size_t batch_runs = std::min(lanes, n - i / lanes * lanes);
    row.wall_time_s = clocks[i].seconds() / static_cast<double>(batch_runs);
    row.message = outcome.message;
    row.metrics.assign(m.begin(), m.end());
    if (options.keep_trajectories && wanted[v])
      rows.trajectories.push_back(trajectory[i].take(s.variants[v].name, runs[i].factors));
  }
  return rows;
}

std::chrono::steady_clock::time_point wall_deadline(std::chrono::steady_clock::time_point start,
                                                    double limit_s) {
  using clock = std::chrono::steady_clock;
  // Compared in seconds (doubles) first: a limit past what the clock's integer ticks can hold
  // (about 292 years of nanoseconds) would overflow the cast; it is "no limit".
  const double room = std::chrono::duration<double>(clock::time_point::max() - start).count() * 0.5;
  if (!(limit_s < room)) return clock::time_point::max();
  return start + std::chrono::duration_cast<clock::duration>(
                     std::chrono::duration<double>(std::max(0.0, limit_s)));
}

}  // namespace quadmc::runner
