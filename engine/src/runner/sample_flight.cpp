#include "quadmc/runner/sample_flight.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <exception>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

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
  bool reads_steps() const override { return false; }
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

namespace {

// One sample on its way: its rows, configuration, and every run's observers and limits, the
// reference first (the others' difference metrics read its track as it flies).
struct SampleJob {
  io::SampleRows rows;
  std::vector<bool> wanted;
  bool fly = false;  // some run is to be flown and the configuration was built
  FlightConfig cfg;
  std::vector<std::size_t> order;
  std::deque<MetricsAccumulator> metrics;
  std::deque<TrajectoryRecorder> trajectory;
  std::deque<RunClock> clocks;
  std::vector<std::vector<flight::Observer*>> observers;
  std::vector<flight::LockstepRun> runs;
  std::optional<ReferenceRecorder> recorder;
  std::optional<random::Stream> turbulence;
};

void prepare(SampleJob& job, const study::Study& s, std::uint64_t sample,
             const SampleOptions& options, ReferenceTrack& track) {
  const std::size_t V = s.variants.size();
  const std::size_t ref = s.reference_variant;
  io::SampleRows& rows = job.rows;
  rows.sample = sample;
  rows.runs.resize(V);
  for (auto& r : rows.runs) {
    r.status = io::kStatusNotRun;
    r.metrics.assign(kMetricCount, kNaN);
  }
  job.wanted = options.variants.empty() ? std::vector<bool>(V, true) : options.variants;
  bool any = false;
  for (std::size_t v = 0; v < V; ++v) any = any || job.wanted[v];
  if (!any) return;
  job.wanted[ref] = true;  // the difference metrics need it

  try {
    job.cfg = study::config_for_sample(s, sample);
  } catch (const std::exception& e) {
    for (std::size_t v = 0; v < V; ++v)
      if (job.wanted[v]) {
        rows.runs[v].status = static_cast<std::int32_t>(flight::Status::error);
        rows.runs[v].wall_time_s = 0.0;
        rows.runs[v].message = std::string("configuration: ") + e.what();
      }
    return;
  }
  job.fly = true;
  const double steps = job.cfg.scenario.duration / job.cfg.integrator.dt;
  if (std::isfinite(steps) && steps > 0 && steps < 1e9)
    track.reserve(static_cast<std::size_t>(steps) + 2);

  job.order = {ref};
  for (std::size_t v = 0; v < V; ++v)
    if (v != ref && job.wanted[v]) job.order.push_back(v);
  const std::size_t n = job.order.size();
  job.observers.resize(n);
  job.runs.resize(n);
  job.recorder.emplace(track);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t v = job.order[i];
    job.metrics.emplace_back(job.cfg, v == ref ? nullptr : &track);
    job.trajectory.emplace_back(options.decimation);
    job.clocks.emplace_back(options.run_time_limit_s, options.interrupt);
    job.observers[i].push_back(&job.clocks.back());
    job.observers[i].push_back(&job.metrics.back());
    if (v == ref) job.observers[i].push_back(&*job.recorder);
    if (options.keep_trajectories) job.observers[i].push_back(&job.trajectory.back());
    job.runs[i].factors = s.variants[v].factors;
    job.runs[i].observers = job.observers[i];
    job.runs[i].limits.should_stop = &should_stop;
    job.runs[i].limits.stop_ctx = &job.clocks.back().stop;
  }
  job.turbulence.emplace(s.seed, sample, random::Purpose::turbulence);
}

void finish(SampleJob& job, const study::Study& s, const SampleOptions& options,
            std::vector<flight::Outcome>& outcomes) {
  const flight::Status ref_status = outcomes[0].status;
  for (std::size_t i = 0; i < job.order.size(); ++i) {
    const std::size_t v = job.order[i];
    flight::Outcome& outcome = outcomes[i];
    if (outcome.status == flight::Status::timeout) {  // the runner's limit: say which
      char buf[128];
      std::snprintf(buf, sizeof buf, "wall-time limit of %g s passed at t = %g s",
                    options.run_time_limit_s, outcome.end_time);
      outcome.message = buf;
    }
    const MetricValues m = job.metrics[i].finish(outcome, ref_status);
    auto& row = job.rows.runs[v];
    row.status = static_cast<std::int32_t>(outcome.status);
    // Wall time: a batch's span shared equally by the runs flown in it.
    row.wall_time_s = job.clocks[i].seconds() / static_cast<double>(outcome.batch_runs);
    row.message = outcome.message;
    row.metrics.assign(m.begin(), m.end());
    if (options.keep_trajectories && job.wanted[v])
      job.rows.trajectories.push_back(
          job.trajectory[i].take(s.variants[v].name, job.runs[i].factors));
  }
}

}  // namespace

std::vector<std::optional<io::SampleRows>> fly_samples(const study::Study& s,
                                                       std::span<const std::uint64_t> samples,
                                                       std::span<const SampleOptions> options,
                                                       SampleScratch& scratch) {
  const std::size_t n = samples.size();
  if (options.size() != n) throw std::invalid_argument("fly_samples: one SampleOptions per sample");
  if (scratch.references.size() < n) scratch.references.resize(n);
  std::deque<SampleJob> jobs(n);
  std::vector<flight::LockstepGroup> groups;
  std::vector<std::size_t> flown;  // the jobs behind groups
  for (std::size_t j = 0; j < n; ++j) {
    prepare(jobs[j], s, samples[j], options[j], scratch.references[j]);
    if (!jobs[j].fly) continue;
    groups.push_back({&jobs[j].cfg, jobs[j].runs, &*jobs[j].turbulence});
    flown.push_back(j);
  }
  const flight::Simd simd =
      !options.empty() && options[0].simd ? *options[0].simd : flight::simd_level();
  std::vector<std::vector<flight::Outcome>> outcomes = flight::fly_lockstep(groups, simd);
  std::vector<std::optional<io::SampleRows>> out(n);
  if (n > 0 && options[0].interrupt && options[0].interrupt->load()) return out;  // all nullopt
  for (std::size_t g = 0; g < flown.size(); ++g)
    finish(jobs[flown[g]], s, options[flown[g]], outcomes[g]);
  for (std::size_t j = 0; j < n; ++j) out[j] = std::move(jobs[j].rows);
  return out;
}

std::optional<io::SampleRows> fly_sample(const study::Study& s, std::uint64_t sample,
                                         const SampleOptions& options, SampleScratch& scratch) {
  return std::move(fly_samples(s, std::span<const std::uint64_t>(&sample, 1),
                               std::span<const SampleOptions>(&options, 1), scratch)[0]);
}

std::size_t samples_per_batch(const study::Study& s, flight::Simd simd) {
  const std::size_t V = s.variants.size();
  std::size_t lanes = 1;
  try {
    lanes = static_cast<std::size_t>(flight::lockstep_lanes(s.base, simd));
  } catch (const std::exception&) {
    return 1;
  }
  if (lanes <= 1 || V == 0) return 1;
  return lanes / std::gcd(lanes, V);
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
