// quadmc_bench_batch: what runner::run_batch costs per block beyond flying it -- the gap between
// a block's last sample finishing and run_batch returning with it written (an MPI worker asks
// for its next block only then). Flights are stand-ins that sleep a fixed time, so the figure is
// the driver's, not the physics'; the baseline is the same flights through a bare
// tbb::parallel_for in the same run. Not a test: numbers go to docs/cluster.md.
//
//   quadmc_bench_batch [--blocks N] [--block B] [--flight-ms D] [--threads T]
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "quadmc/runner/batch.hpp"

using namespace quadmc;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  int blocks = 200, block = 4, threads = 2;
  double flight_ms = 2.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--blocks" && i + 1 < argc)
      blocks = std::atoi(argv[++i]);
    else if (a == "--block" && i + 1 < argc)
      block = std::atoi(argv[++i]);
    else if (a == "--flight-ms" && i + 1 < argc)
      flight_ms = std::atof(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  const auto flight = std::chrono::duration<double, std::milli>(flight_ms);
  auto fake = [&](std::uint64_t k) -> std::optional<io::SampleRows> {
    std::this_thread::sleep_for(flight);
    io::SampleRows s;
    s.sample = k;
    s.runs.resize(1);
    return s;
  };
  std::vector<std::uint64_t> samples(static_cast<std::size_t>(block));
  for (int i = 0; i < block; ++i) samples[static_cast<std::size_t>(i)] = i;

  // Baseline: the flights alone, one task each, on an arena of the same size.
  const auto t0 = Clock::now();
  for (int b = 0; b < blocks; ++b) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, samples.size(), 1),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (auto i = r.begin(); i != r.end(); ++i) (void)fake(samples[i]);
          },
          tbb::simple_partitioner());
    });
  }
  const double bare_s = std::chrono::duration<double>(Clock::now() - t0).count();

  // run_batch, as an MPI worker calls it: one sink call per block.
  runner::BatchOptions o;
  o.threads = threads;
  o.flush_samples = static_cast<std::size_t>(block);
  std::size_t written = 0;
  const auto t1 = Clock::now();
  for (int b = 0; b < blocks; ++b)
    runner::run_batch(
        samples, fake, [&](std::span<const io::SampleRows> s) { written += s.size(); }, o, nullptr);
  const double batch_s = std::chrono::duration<double>(Clock::now() - t1).count();
  if (written != static_cast<std::size_t>(blocks) * samples.size()) return 1;

  std::printf("%d blocks of %d samples, %.1f ms flights, %d threads\n", blocks, block, flight_ms,
              threads);
  std::printf("bare parallel_for: %.3f s = %.2f ms per block\n", bare_s, 1e3 * bare_s / blocks);
  std::printf("run_batch:         %.3f s = %.2f ms per block\n", batch_s, 1e3 * batch_s / blocks);
  std::printf("run_batch overhead: %.2f ms per block; throughput ratio to bare %.3f\n",
              1e3 * (batch_s - bare_s) / blocks, bare_s / batch_s);
  return 0;
}
