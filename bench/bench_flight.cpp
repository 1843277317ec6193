// quadmc_bench: flights/s and RK4 steps/s of the paper scenario (25 s, full model: gyro,
// centripetal, drag, wind; BLDC motors; dt = 1 ms) end to end -- flight::fly, the kernel at width
// 1 (the scalar path, as `quadmc rerun` flies), with the runner's metrics observer -- on 1 thread
// and on all threads, and the ratio to a minimal hand-written loop of the same equations timed in
// the same run; the kernel at the wider widths (flight::fly_lockstep) on 1 thread at every
// instruction set the CPU runs, and
// samples of 2 runs flown a batch each against sharing batches. Medians
// of several repetitions. Not a test: numbers go to docs/performance.md.
//   quadmc_bench [--reps N] [--flights N] [--threads N] [--turbulence]
// --turbulence flies every engine measurement with Dryden turbulence on (as the shipped studies
// do); the hand loop has none, so then read the ratios to the scalar engine, not to it.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "hand_loop.hpp"
#include "median.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/runner/metrics.hpp"

using namespace quadmc;
using Clock = std::chrono::steady_clock;

namespace {

using quadmc::bench::median;

struct Rate {
  double flights_per_s, steps_per_s;
  double steps_per_cpu_s;  // per second of CPU time actually received by the flights
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// `flights` flights of the paper scenario on `threads` threads; returns the rates.
// An observer that does nothing: what the flight loop's per-step sample costs by itself.
struct NullObserver final : flight::Observer {
  void on_step(const flight::StepSample&) override {}
};

enum class Observe { metrics, null_observer, none };

Rate time_flights(const FlightConfig& cfg, const Factors& f, int flights, int threads,
                  Observe observe = Observe::metrics) {
  std::vector<long> steps(flights, 0);
  std::vector<double> cpu(flights, 0.0);
  tbb::task_arena arena(threads);
  const auto t0 = Clock::now();
  arena.execute([&] {
    tbb::parallel_for(0, flights, [&](int i) {
      const double c0 = thread_cpu_seconds();
      random::Stream turbulence(1, static_cast<std::uint64_t>(i), random::Purpose::turbulence);
      runner::MetricsAccumulator metrics(cfg, nullptr);
      NullObserver null_observer;
      flight::Observer* obs[] = {
          observe == Observe::metrics ? static_cast<flight::Observer*>(&metrics) : &null_observer};
      const auto out =
          flight::fly(cfg, f, &turbulence,
                      std::span<flight::Observer* const>(obs, observe == Observe::none ? 0 : 1));
      (void)metrics.finish(out, out.status);
      steps[i] = out.steps;
      cpu[i] = thread_cpu_seconds() - c0;
    });
  });
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  long total = 0;
  double cpu_total = 0;
  for (int i = 0; i < flights; ++i) {
    total += steps[i];
    cpu_total += cpu[i];
  }
  return {flights / s, total / s, total / cpu_total};
}

// `flights` flights in lockstep batches (flight::fly_lockstep at `level`) on 1 thread, each with
// the runner's metrics observer.
Rate time_lockstep(const FlightConfig& cfg, const Factors& f, int flights, flight::Simd level) {
  std::vector<runner::MetricsAccumulator> metrics;
  metrics.reserve(flights);
  std::vector<flight::Observer*> obs(flights);
  std::vector<flight::LockstepRun> runs(flights);
  for (int i = 0; i < flights; ++i) {
    metrics.emplace_back(cfg, nullptr);
    obs[i] = &metrics.back();
    runs[i] = {f, std::span<flight::Observer* const>(&obs[i], 1), {}};
  }
  const random::Stream turbulence(1, 0, random::Purpose::turbulence);
  const double c0 = thread_cpu_seconds();
  const auto t0 = Clock::now();
  const auto out = flight::fly_lockstep(cfg, runs, &turbulence, level);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = thread_cpu_seconds() - c0;
  long total = 0;
  for (int i = 0; i < flights; ++i) {
    (void)metrics[i].finish(out[i], out[i].status);
    total += out[i].steps;
  }
  return {flights / s, total / s, total / cpu};
}

// Samples of two runs each (the sensitivity study's shape), `samples` of them, each on its own
// configuration (another wind direction) and stream, on 1 thread at `level`: flown a sample per
// fly_lockstep call (lanes left empty, as before samples shared batches) or all in one call
// (packed into whole batches).
Rate time_samples(const FlightConfig& base, const Factors& f, int samples, flight::Simd level,
                  bool shared) {
  constexpr int kRuns = 2;
  std::vector<FlightConfig> cfgs(samples, base);
  std::vector<random::Stream> streams;
  std::vector<runner::MetricsAccumulator> metrics;
  metrics.reserve(samples * kRuns);
  std::vector<flight::Observer*> obs(samples * kRuns);
  std::vector<flight::LockstepRun> runs(samples * kRuns);
  std::vector<flight::LockstepGroup> groups;
  const Factors off{};
  for (int k = 0; k < samples; ++k) {
    cfgs[k].wind.direction = 0.3 * k;
    streams.emplace_back(1, static_cast<std::uint64_t>(k), random::Purpose::turbulence);
  }
  for (int k = 0; k < samples; ++k) {
    for (int i = 0; i < kRuns; ++i) {
      const int j = k * kRuns + i;
      metrics.emplace_back(cfgs[k], nullptr);
      obs[j] = &metrics.back();
      runs[j] = {i == 0 ? off : f, std::span<flight::Observer* const>(&obs[j], 1), {}};
    }
    groups.push_back(
        {&cfgs[k], std::span<const flight::LockstepRun>(&runs[k * kRuns], kRuns), &streams[k]});
  }
  const double c0 = thread_cpu_seconds();
  const auto t0 = Clock::now();
  long total = 0;
  const auto count = [&](const std::vector<std::vector<flight::Outcome>>& out) {
    for (const auto& g : out)
      for (const auto& o : g) total += o.steps;
  };
  if (shared) {
    count(flight::fly_lockstep(groups, level));
  } else {
    for (const auto& g : groups)
      count(flight::fly_lockstep(std::span<const flight::LockstepGroup>(&g, 1), level));
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = thread_cpu_seconds() - c0;
  return {samples * kRuns / s, total / s, total / cpu};
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 5, flights = 8, threads = tbb::info::default_concurrency();
  bool turbulent = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--flights") && i + 1 < argc)
      flights = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--turbulence"))
      turbulent = true;
    else {
      std::printf("usage: quadmc_bench [--reps N] [--flights N] [--threads N] [--turbulence]\n");
      return 2;
    }
  }
  FlightConfig cfg;  // the paper's scenario and parameters (params.hpp defaults)
  cfg.wind.turbulence.enabled = turbulent;
  const Factors full{true, true, true, true, false};
  const long steps_per_flight = std::lround(cfg.scenario.duration / cfg.integrator.dt);
  std::printf("paper scenario: %.0f s, dt = %g s, full model, %s motors%s; %d reps, median\n",
              cfg.scenario.duration, cfg.integrator.dt,
              cfg.motor.model == MotorModel::bldc ? "bldc" : "ideal",
              turbulent ? ", Dryden turbulence (not in the hand loop)" : "", reps);

  std::vector<double> hand;
  double checksum = 0;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    checksum += bench::hand_loop(cfg, steps_per_flight);
    hand.push_back(steps_per_flight / std::chrono::duration<double>(Clock::now() - t0).count());
  }
  const double hand_rate = median(hand);

  auto measure = [&](int n, int count, Observe with_metrics = Observe::metrics) {
    std::vector<double> f, s, c;
    for (int r = 0; r < reps; ++r) {
      const Rate x = time_flights(cfg, full, count, n, with_metrics);
      f.push_back(x.flights_per_s);
      s.push_back(x.steps_per_s);
      c.push_back(x.steps_per_cpu_s);
    }
    return Rate{median(f), median(s), median(c)};
  };
  const Rate one = measure(1, std::max(1, flights / threads));
  // The lockstep path on 1 thread at every instruction set this CPU runs, in batches of its width
  // (at least one full batch).
  struct Lockstep {
    flight::Simd level;
    Rate rate;
  };
  std::vector<Lockstep> lockstep;
  for (const flight::Simd level : {flight::Simd::sse2, flight::Simd::avx2, flight::Simd::avx512}) {
    if (!flight::simd_supported(level)) continue;
    const int n = std::max(flight::simd_lanes(level), std::max(1, flights / threads));
    std::vector<double> f, st, c;
    for (int r = 0; r < reps; ++r) {
      const Rate x = time_lockstep(cfg, full, n, level);
      f.push_back(x.flights_per_s);
      st.push_back(x.steps_per_s);
      c.push_back(x.steps_per_cpu_s);
    }
    lockstep.push_back({level, {median(f), median(st), median(c)}});
  }
  // Samples of 2 runs at the widest level: a batch each against sharing batches.
  const flight::Simd widest = lockstep.empty() ? flight::Simd::sse2 : lockstep.back().level;
  const int samples = std::max(flight::simd_lanes(widest), std::max(1, flights / threads)) / 2 * 2;
  Rate alone{}, shared{};
  if (!lockstep.empty()) {
    std::vector<double> a, b;
    for (int r = 0; r < reps; ++r) {
      a.push_back(time_samples(cfg, full, samples, widest, false).steps_per_s);
      b.push_back(time_samples(cfg, full, samples, widest, true).steps_per_s);
    }
    alone.steps_per_s = median(a);
    shared.steps_per_s = median(b);
  }
  const Rate all = measure(threads, flights);
  const Rate bare = measure(1, std::max(1, flights / threads), Observe::none);
  const Rate null_obs = measure(1, std::max(1, flights / threads), Observe::null_observer);

  std::printf("hand-written loop (1 thread):  %12.0f RK4 steps/s   (checksum %.3g)\n", hand_rate,
              checksum);
  std::printf(
      "kernel x1 (scalar), 1 thread:  %12.0f RK4 steps/s  %8.2f flights/s  ratio to hand "
      "loop %.2f\n",
      one.steps_per_s, one.flights_per_s, one.steps_per_s / hand_rate);
  for (const Lockstep& l : lockstep)
    std::printf(
        "kernel %-6s x%d, 1 thread:    %12.0f RK4 steps/s  %8.2f flights/s  ratio to hand "
        "loop %.2f, to width 1 %.2f\n",
        flight::simd_name(l.level), flight::simd_lanes(l.level), l.rate.steps_per_s,
        l.rate.flights_per_s, l.rate.steps_per_s / hand_rate, l.rate.steps_per_s / one.steps_per_s);
  if (!lockstep.empty())
    std::printf(
        "samples of 2 runs, %s x%d:    %12.0f RK4 steps/s sharing batches, %.0f a batch each "
        "(ratio %.2f)\n",
        flight::simd_name(widest), flight::simd_lanes(widest), shared.steps_per_s,
        alone.steps_per_s, shared.steps_per_s / alone.steps_per_s);
  std::printf(
      "engine, %d threads:             %12.0f RK4 steps/s  %8.2f flights/s  parallel "
      "efficiency %.1f %%\n",
      threads, all.steps_per_s, all.flights_per_s,
      100.0 * all.steps_per_s / (threads * one.steps_per_s));
  std::printf(
      "flight::fly alone, 1 thread:    %12.0f RK4 steps/s  (no observer: the metrics "
      "observer costs %.1f %%)\n",
      bare.steps_per_s, 100.0 * (bare.steps_per_s / one.steps_per_s - 1.0));
  std::printf(
      "flight::fly + no-op observer:   %12.0f RK4 steps/s  (the per-step sample alone "
      "costs %.1f %%)\n",
      null_obs.steps_per_s, 100.0 * (bare.steps_per_s / null_obs.steps_per_s - 1.0));
  std::printf(
      "per CPU-second received:         1 thread %.0f, %d threads %.0f steps/s "
      "(CPU-time efficiency %.1f %%: below 100 %% is the code's own scaling loss, the rest "
      "of a low parallel efficiency is other load on the machine)\n",
      one.steps_per_cpu_s, threads, all.steps_per_cpu_s,
      100.0 * all.steps_per_cpu_s / one.steps_per_cpu_s);
  std::printf("hardware threads: %u\n", std::thread::hardware_concurrency());
  return 0;
}
