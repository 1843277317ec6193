#pragma once
// `quadmc run` as a library call: a study -> NAME.h5, through NAME.h5.partial (resumable), on a
// oneTBB arena, with progress, shards and clean interruption.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

#include "quadmc/flight/lockstep.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/runner/batch.hpp"
#include "quadmc/runner/progress.hpp"
#include "quadmc/runner/shard.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::runner {

struct RunOptions {
  std::filesystem::path output;  // NAME.h5
  int threads = 0;               // 0: all
  bool resume = false;           // continue NAME.h5.partial
  bool force = false;            // replace an existing NAME.h5 / NAME.h5.partial
  Shard shard;
  ProgressMode progress = ProgressMode::automatic;
  std::size_t flush_samples = 64;
  double flush_seconds = 5.0;
  const std::atomic<bool>* interrupt = nullptr;
  std::ostream* log = nullptr;  // progress and messages (std::cerr when null)
  // Told the runs done, failed and to fly on the writing thread about every 0.2 s and at the
  // end (Progress::listen); it may set `interrupt` to stop the run cleanly.
  Progress::Listener on_progress;
  // The flight path (quadmc run --simd, QUADMC_SIMD); every level gives the same bits.
  flight::Simd simd = flight::simd_level();
  // Flies the samples left to do and feeds the file's sink: run_batch on this machine when
  // empty; the MPI coordinator (quadmc/mpi/mpi_runner.hpp) spreads them over ranks instead.
  BatchFunction batch;
};

struct RunReport {
  std::uint64_t samples_total = 0;    // in this shard
  std::uint64_t samples_skipped = 0;  // already done (resume)
  std::uint64_t runs_done = 0;        // flown now
  std::uint64_t runs_failed = 0;      // status != ok, over the whole file
  bool interrupted = false;
  std::filesystem::path partial;  // set when interrupted
};

std::filesystem::path partial_path(const std::filesystem::path& output);

// The file's fixed content: provenance, variants, parameter values, metric specs, empty rows.
io::Results make_skeleton(const study::Study& s, const Shard& shard);

// Indices into metric_specs() of the metrics the study asks for (all when it lists none).
std::vector<std::size_t> selected_metrics(const study::Study& s);

// The study's per-sample function as run_study flies it (kept trajectories, selected metrics, time
// limit), with its own per-thread scratch: MPI worker ranks fly their samples with it.
SampleFunction sample_function(const study::Study& s, const std::atomic<bool>* interrupt,
                               flight::Simd simd = flight::simd_level());
// Several consecutive samples at once (fly_samples), rows as sample_function gives them.
GroupFunction group_function(const study::Study& s, const std::atomic<bool>* interrupt,
                             flight::Simd simd = flight::simd_level());
// Has run_batch fly the samples of `s` in groups that fill whole lockstep batches on the
// flight path `simd` (samples_per_batch).
void set_grouping(BatchOptions& bo, const study::Study& s, const std::atomic<bool>* interrupt,
                  flight::Simd simd);

// Throws std::runtime_error (existing output without --force, a partial file of another study,
// ...) before any flight starts.
RunReport run_study(const study::Study& s, const RunOptions& options);

}  // namespace quadmc::runner
