#include "quadmc/runner/sample_flight.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include "quadmc/flight/flight.hpp"
#include "quadmc/random/stream.hpp"

namespace quadmc::runner {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct StopContext {
  std::chrono::steady_clock::time_point deadline;
  const std::atomic<bool>* interrupt;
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

  flight::Status ref_status = flight::Status::error;
  for (const std::size_t v : order) {
    const Factors& factors = s.variants[v].factors;
    random::Stream turbulence(s.seed, sample, random::Purpose::turbulence);
    MetricsAccumulator metrics(cfg, v == ref ? nullptr : &scratch.reference);
    ReferenceRecorder recorder(scratch.reference);
    TrajectoryRecorder trajectory(options.decimation);
    std::vector<flight::Observer*> observers{&metrics};
    if (v == ref) observers.push_back(&recorder);
    if (options.keep_trajectories) observers.push_back(&trajectory);

    const auto start = std::chrono::steady_clock::now();
    StopContext stop{wall_deadline(start, options.run_time_limit_s), options.interrupt};
    flight::Limits limits;
    limits.should_stop = &should_stop;
    limits.stop_ctx = &stop;
    flight::Outcome outcome;
    try {
      outcome = flight::fly(cfg, factors, &turbulence, observers, limits);
    } catch (const std::exception& e) {
      outcome.status = flight::Status::error;
      outcome.end_time = kNaN;
      outcome.message = std::string("exception: ") + e.what();
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.interrupt && options.interrupt->load()) return std::nullopt;
    if (outcome.status == flight::Status::timeout) {  // the runner's limit: say which
      char buf[128];
      std::snprintf(buf, sizeof buf, "wall-time limit of %g s passed at t = %g s",
                    options.run_time_limit_s, outcome.end_time);
      outcome.message = buf;
    }
    if (v == ref) ref_status = outcome.status;
    const MetricValues m = metrics.finish(outcome, ref_status);
    auto& row = rows.runs[v];
    row.status = static_cast<std::int32_t>(outcome.status);
    row.wall_time_s = wall;
    row.message = outcome.message;
    row.metrics.assign(m.begin(), m.end());
    if (options.keep_trajectories && wanted[v])
      rows.trajectories.push_back(trajectory.take(s.variants[v].name, factors));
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
