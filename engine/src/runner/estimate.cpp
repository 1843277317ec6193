#include "quadmc/runner/estimate.hpp"

#include <sys/sysinfo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/model/turbulence.hpp"
#include "quadmc/runner/metrics.hpp"
#include "quadmc/runner/sample_flight.hpp"

namespace quadmc::runner {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kThreadEfficiency = 0.98;  // docs/performance.md, 2 threads
// Start-up, results file creation, flushes and fsyncs of `quadmc run`, and the compression and
// writing of kept trajectories, which the timed flights leave out. Measured on a quiet machine
// (docs/studies.md, "The estimate"): inertia-sweep.json (18 runs, 0.132 s of flying on 2
// threads) took 0.16 s in all; paper-table1.json (3 runs, 0.044 s of flying, 2.34 MB of
// trajectories) 0.17-0.20 s. Under load it was 0.37 s for smoke.json (0.08 s quiet).
constexpr double kFixedOverhead_s = 0.05;
constexpr double kTrajectorySecondsPerByte = 0.04e-6;  // 0.04 s per MB of raw trajectory data
constexpr double kSignalsPerStep = 39;  // TrajectoryRecorder: t + 38 signal components
constexpr double kReferenceStride = ReferenceTrack::kStride;

struct StopAt {
  Clock::time_point deadline;
};
bool past_deadline(void* ctx) {
  return Clock::now() > static_cast<StopAt*>(ctx)->deadline;
}

double available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  struct sysinfo si {};
  if (sysinfo(&si) == 0) return static_cast<double>(si.freeram) * si.mem_unit;
  return 0;
}

// The study's most expensive variant (most factors on): the factors are multipliers, so every
// variant runs the same arithmetic and differs only slightly.
const study::Variant& costliest(const study::Study& s) {
  const auto cost = [](const Factors& f) {
    return int(f.gyro) + int(f.centripetal) + int(f.drag) + int(f.wind) + int(f.rotor_inertia);
  };
  return *std::max_element(s.variants.begin(), s.variants.end(), [&](const auto& a, const auto& b) {
    return cost(a.factors) < cost(b.factors);
  });
}

}  // namespace

std::string human_seconds(double s) {
  char buf[64];
  if (!std::isfinite(s)) return "unbounded";
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.3g s", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.3g min", s / 60);
  else if (s < 3 * 86400)
    std::snprintf(buf, sizeof buf, "%.3g h", s / 3600);
  else
    std::snprintf(buf, sizeof buf, "%.3g days", s / 86400);
  return buf;
}

std::string human_bytes(double b) {
  char buf[64];
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (b >= 1000 && u < 5) {
    b /= 1000;
    ++u;
  }
  std::snprintf(buf, sizeof buf, "%.3g %s", b, units[u]);
  return buf;
}

Estimate estimate_resources(const study::Study& s, unsigned threads) {
  Estimate e;
  e.threads = std::max(1u, threads);
  const FlightConfig cfg = study::config_for_sample(s, 0);
  const double steps = cfg.scenario.duration / cfg.integrator.dt + 2;
  const double V = static_cast<double>(s.variants.size());
  const double runs = static_cast<double>(s.run_count());
  const double columns = static_cast<double>(kMetricCount + s.parameters.size()) + 3;
  const double kept = static_cast<double>(s.outputs.trajectory_samples.size());
  const double traj_per_sample =
      V * (steps / s.outputs.trajectory_decimation + 2) * kSignalsPerStep * sizeof(double);
  // Per thread: the references' tracks of the samples it flies at once (samples_per_batch), with
  // the wind path and turbulence draws their batches share (flight/lockstep), and one sample's
  // trajectories; plus the whole table.
  const double group = static_cast<double>(samples_per_batch(s, flight::simd_level()));
  const double per_step = kReferenceStride + flight::kSharedPathPerStep +
                          (cfg.wind.turbulence.enabled ? model::turbulence::kNormalsPerStep : 0);
  e.memory_bytes =
      e.threads * (group * steps * per_step * sizeof(double) + (kept > 0 ? traj_per_sample : 0.0)) +
      runs * columns * sizeof(double) + 64e6;  // + the program itself
  e.trajectory_bytes = kept * traj_per_sample;
  e.disk_bytes = runs * columns * sizeof(double) + e.trajectory_bytes;
  e.memory_available = available_memory();
  std::error_code ec;
  const auto sp = std::filesystem::space(".", ec);
  e.disk_available = ec ? 0.0 : static_cast<double>(sp.available);
  return e;
}

Estimate estimate_study(const study::Study& s, unsigned threads, double budget_s) {
  Estimate e = estimate_resources(s, threads);
  const study::Variant& v = costliest(s);

  // 1. Rate probe (bounded): sample 0, the costliest variant, at most a quarter of the budget.
  FlightConfig probe = study::config_for_sample(s, 0);
  const double dt = probe.integrator.dt;
  const double probe_steps = std::min(probe.scenario.duration / dt, 2000.0);
  probe.scenario.duration = std::max(1.0, std::floor(probe_steps)) * dt;
  StopAt stop{Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(budget_s / 4))};
  flight::Limits limits;
  limits.should_stop = past_deadline;
  limits.stop_ctx = &stop;
  limits.check_every = 100;
  random::Stream turbulence(s.seed, 0, random::Purpose::turbulence);
  auto t0 = Clock::now();
  const auto outcome = flight::fly(probe, v.factors, &turbulence, {}, limits);
  const double probe_wall = std::chrono::duration<double>(Clock::now() - t0).count();
  e.probe_cut = outcome.status == flight::Status::timeout;
  const double rate =
      std::max(1.0, static_cast<double>(outcome.steps)) / std::max(probe_wall, 1e-6);

  // 2. Up to three samples through the runner's own path (metrics included, several samples
  //    sharing lockstep batches as run groups them: the picks repeated to whole groups), each
  //    cut so all of their variants fit the rest of the budget.
  std::vector<std::uint64_t> picks{0};
  const std::uint64_t n = s.sample_count();
  for (std::uint64_t k : {n / 2, n - 1})
    if (std::find(picks.begin(), picks.end(), k) == picks.end()) picks.push_back(k);
  const std::size_t group = samples_per_batch(s, flight::simd_level());
  std::vector<std::uint64_t> flown;
  while (flown.size() < picks.size() || flown.size() % group != 0)
    flown.push_back(picks[flown.size() % picks.size()]);
  const double per_flight = 0.75 * budget_s / static_cast<double>(flown.size() * s.variants.size());
  bool duration_varied = false;
  for (const auto& p : s.parameters)
    duration_varied = duration_varied || p.pointer == "/scenario/duration";
  double sum = 0;
  int count = 0;
  double fraction = 0;
  if (!duration_varied) {  // else it cannot be cut: judge by the probe alone
    const FlightConfig full = study::config_for_sample(s, 0);
    const double steps_full = full.scenario.duration / full.integrator.dt;
    const double steps_cut = std::clamp(std::floor(per_flight * rate), 1.0, std::floor(steps_full));
    study::Study t = s;
    t.base_json["scenario"]["duration"] = steps_cut * full.integrator.dt;
    t.outputs.trajectory_samples.clear();
    SampleOptions so;
    // Bounded even if the rate probe misjudged; a lockstep batch flies its runs in one span.
    so.run_time_limit_s = 4 * per_flight * flight::lockstep_lanes(full, flight::simd_level()) + 0.5;
    const std::vector<SampleOptions> o(flown.size(), so);
    SampleScratch scratch;
    const auto rows = fly_samples(t, flown, o, scratch);
    for (const auto& r : rows) {
      if (!r) continue;
      for (const auto& run : r->runs) {
        sum += run.wall_time_s * steps_full / steps_cut;
        ++count;
      }
      ++e.timed_samples;
    }
    fraction = steps_cut / steps_full;
  }
  e.timed_fraction = fraction;
  e.per_run_s = count ? sum / count
                      : (probe.scenario.duration / dt > 0
                             ? (study::config_for_sample(s, 0).scenario.duration / dt) / rate
                             : 0.0);
  // A thread flies all variants of a sample, so samples are spread over the threads: fewer
  // samples than threads leave threads idle.
  const double samples = static_cast<double>(s.sample_count());
  const double busy = std::min<double>(e.threads, samples);
  e.total_s = e.per_run_s * static_cast<double>(s.variants.size()) * samples /
                  (busy * (busy > 1 ? kThreadEfficiency : 1.0)) +
              kFixedOverhead_s + e.trajectory_bytes * kTrajectorySecondsPerByte;
  return e;
}

ResourceVerdict judge(const study::Study& s, const Estimate& e, bool allow_large, bool timed) {
  ResourceVerdict v;
  if (timed && e.per_run_s > s.outputs.run_time_limit_s)
    v.warnings.push_back("/outputs/run_time_limit_s: every run would exceed it: about " +
                         human_seconds(e.per_run_s) + " per run here against a limit of " +
                         human_seconds(s.outputs.run_time_limit_s) +
                         ", so runs would end with status timeout; raise the limit, or shorten "
                         "/base/scenario/duration or lengthen /base/integrator/dt");
  auto need = [&](const char* what, double needed, double have, const char* fix) {
    if (have <= 0 || needed <= have) return;
    std::string msg = std::string("needs about ") + human_bytes(needed) + " of " + what +
                      ", this machine has " + human_bytes(have) + " available; " + fix;
    if (allow_large)
      v.warnings.push_back(msg + " (accepted: --allow-large)");
    else
      v.errors.push_back(msg + ", or pass --allow-large to run it anyway");
  };
  need("memory", e.memory_bytes, e.memory_available,
       "use fewer --threads, fewer trajectory samples, a larger trajectory_decimation or a "
       "shorter flight");
  need("disk (current directory)", e.disk_bytes, e.disk_available,
       "free space, keep fewer trajectories or split the study into shards");
  return v;
}

}  // namespace quadmc::runner
