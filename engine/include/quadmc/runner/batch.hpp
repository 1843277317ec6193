#pragma once
// The batch driver: runs a list of samples on a oneTBB arena (one task per sample, or per group
// of consecutive samples flown together: BatchOptions::fly_group) and hands the
// finished samples, in batches, to one sink on the calling thread -- the only thread that touches
// HDF5 (Debian's HDF5 is not thread-safe). The sample function is injected, so the driver's
// durability and determinism are testable without physics.
//
// Results never depend on scheduling: every sample is a pure function of its index, and the sink
// writes rows by run_id; only the grouping into batches depends on timing.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "quadmc/io/results.hpp"
#include "quadmc/runner/progress.hpp"

namespace quadmc::runner {

// Flies one sample; std::nullopt when it was interrupted (the sample is then not written).
using SampleFunction = std::function<std::optional<io::SampleRows>(std::uint64_t sample)>;
using Sink = std::function<void(std::span<const io::SampleRows>)>;
// Flies several samples at once (their runs sharing lockstep batches); one entry per sample,
// std::nullopt for one that was interrupted.
using GroupFunction = std::function<std::vector<std::optional<io::SampleRows>>(
    std::span<const std::uint64_t> samples)>;

struct BatchOptions {
  int threads = 0;                               // 0: all hardware threads
  std::size_t flush_samples = 64;                // flush after this many finished samples ...
  double flush_seconds = 5.0;                    // ... or this long after the previous flush
  const std::atomic<bool>* interrupt = nullptr;  // set (e.g. by SIGINT): stop starting samples
  // When set, tasks of `group` consecutive samples of the list are flown by fly_group instead
  // of one by one by the SampleFunction (the results are the same bit for bit).
  GroupFunction fly_group;
  std::size_t group = 1;
};

struct BatchSummary {
  std::uint64_t samples_done = 0;
  std::uint64_t runs_done = 0;
  std::uint64_t runs_failed = 0;  // status != ok
  bool interrupted = false;
};

BatchSummary run_batch(std::span<const std::uint64_t> samples, const SampleFunction& fly,
                       const Sink& sink, const BatchOptions& options, Progress* progress);

// run_batch's signature: how run_study has its samples flown (RunOptions::batch).
using BatchFunction =
    std::function<BatchSummary(std::span<const std::uint64_t>, const SampleFunction&, const Sink&,
                               const BatchOptions&, Progress*)>;

// The number of threads `threads` means (0: all).
int resolve_threads(int threads);

}  // namespace quadmc::runner
