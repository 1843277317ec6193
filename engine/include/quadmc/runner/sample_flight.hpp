#pragma once
// One Monte Carlo sample of a study: every variant flown on the sample's configuration with a
// fresh copy of the sample's turbulence stream (common random numbers across variants), the
// reference first so the others' difference metrics accumulate on the fly against its track.

#include <atomic>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "quadmc/flight/lockstep.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/runner/metrics.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::runner {

struct SampleOptions {
  bool keep_trajectories = false;
  int decimation = 10;
  double run_time_limit_s = 60.0;                // wall time per flight; then status timeout
  const std::atomic<bool>* interrupt = nullptr;  // set: stop, and return std::nullopt
  std::vector<bool> variants;                    // which to fly (empty: all); the reference
                                                 // is flown whenever any other is
  // Flight path: the lockstep kernel of an instruction set, or flight::fly one run at a time
  // (Simd::scalar); empty: flight::simd_level(). The results are the same bit for bit.
  std::optional<flight::Simd> simd;
};

// Per-thread scratch reused across samples (the references' tracks, one per sample flown at
// once, preallocated).
struct SampleScratch {
  std::vector<ReferenceTrack> references;
};

// Rows of one sample: a run not selected by `options.variants` keeps status kStatusNotRun.
std::optional<io::SampleRows> fly_sample(const study::Study& s, std::uint64_t sample,
                                         const SampleOptions& options, SampleScratch& scratch);

// Rows of several samples flown together, options[i] for samples[i] (the flight path and the
// interrupt are options[0]'s): their runs share lockstep batches when a sample has fewer runs
// than lanes (flight::fly_lockstep of several groups), and each sample's rows equal, bit for bit,
// what fly_sample gives it alone. Interrupted: every entry std::nullopt.
std::vector<std::optional<io::SampleRows>> fly_samples(const study::Study& s,
                                                       std::span<const std::uint64_t> samples,
                                                       std::span<const SampleOptions> options,
                                                       SampleScratch& scratch);

// How many samples of `s` fill whole batches at `simd`: lanes / gcd(lanes, variants) (1 when
// the study's runs are not batched, or a sample fills its batches alone).
std::size_t samples_per_batch(const study::Study& s, flight::Simd simd);

}  // namespace quadmc::runner
