#include "sample_job.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>

namespace quadmc::runner {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void SampleJob::prepare(const study::Study& s, std::uint64_t sample, const SampleOptions& options,
                        ReferenceTrack& track) {
  const std::size_t V = s.variants.size();
  const std::size_t ref = s.reference_variant;
  rows.sample = sample;
  rows.runs.resize(V);
  for (auto& r : rows.runs) {
    r.status = io::kStatusNotRun;
    r.metrics.assign(kMetricCount, kNaN);
  }
  wanted = options.variants.empty() ? std::vector<bool>(V, true) : options.variants;
  bool any = false;
  for (std::size_t v = 0; v < V; ++v) any = any || wanted[v];
  if (!any) return;
  wanted[ref] = true;  // the difference metrics need it

  try {
    config = study::config_for_sample(s, sample);
  } catch (const std::exception& e) {
    for (std::size_t v = 0; v < V; ++v)
      if (wanted[v]) {
        rows.runs[v].status = static_cast<std::int32_t>(flight::Status::error);
        rows.runs[v].wall_time_s = 0.0;
        rows.runs[v].message = std::string("configuration: ") + e.what();
      }
    return;
  }
  flies = true;
  const double steps = config.scenario.duration / config.integrator.dt;
  if (std::isfinite(steps) && steps > 0 && steps < 1e9)
    track.reserve(static_cast<std::size_t>(steps) + 2);

  run_variant = {ref};
  for (std::size_t v = 0; v < V; ++v)
    if (v != ref && wanted[v]) run_variant.push_back(v);
  const std::size_t n = run_variant.size();
  observers.resize(n);
  runs.resize(n);
  reference.emplace(track);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t v = run_variant[i];
    metrics.emplace_back(config, v == ref ? nullptr : &track);
    trajectories.emplace_back(options.decimation);
    clocks.emplace_back(options.run_time_limit_s, options.interrupt);
    observers[i].push_back(&clocks.back());
    observers[i].push_back(&metrics.back());
    if (v == ref) observers[i].push_back(&*reference);
    if (options.keep_trajectories) observers[i].push_back(&trajectories.back());
    runs[i].factors = s.variants[v].factors;
    runs[i].observers = observers[i];
    runs[i].limits.should_stop = &should_stop;
    runs[i].limits.stop_ctx = &clocks.back().stop;
  }
  turbulence.emplace(s.seed, sample, random::Purpose::turbulence);
}

void SampleJob::finish(const study::Study& s, const SampleOptions& options,
                       std::vector<flight::Outcome>& outcomes) {
  const flight::Status ref_status = outcomes[0].status;
  for (std::size_t i = 0; i < run_variant.size(); ++i) {
    const std::size_t v = run_variant[i];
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
    // Wall time: a batch's span shared equally by the runs flown in it.
    row.wall_time_s = clocks[i].seconds() / static_cast<double>(outcome.batch_runs);
    row.message = outcome.message;
    row.metrics.assign(m.begin(), m.end());
    if (options.keep_trajectories && wanted[v])
      rows.trajectories.push_back(trajectories[i].take(s.variants[v].name, runs[i].factors));
  }
}

}  // namespace quadmc::runner
