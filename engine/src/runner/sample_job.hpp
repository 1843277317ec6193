#pragma once
// One sample on its way through fly_samples: its rows, its configuration, and every run's
// observers and limits, the reference first (the others' difference metrics read its track as it
// flies). prepare builds what the lockstep driver flies; finish turns the outcomes into rows.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "quadmc/flight/lockstep.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/random/stream.hpp"
#include "quadmc/runner/metrics.hpp"
#include "quadmc/runner/sample_flight.hpp"
#include "quadmc/study/study.hpp"
#include "run_clock.hpp"
#include "trajectory_recorder.hpp"

namespace quadmc::runner {

struct SampleJob {
  // Rows of every variant (kStatusNotRun where not flown), the variants to fly and, when some
  // are (the reference among them), the runs: the observers of each (deques: they stay put).
  void prepare(const study::Study& s, std::uint64_t sample, const SampleOptions& options,
               ReferenceTrack& track);
  // The rows of the runs flown, from their outcomes (in the order of `run_variant`).
  void finish(const study::Study& s, const SampleOptions& options,
              std::vector<flight::Outcome>& outcomes);

  io::SampleRows rows;
  std::vector<bool> wanted;                // per variant: flown
  bool flies = false;                      // some run is to be flown and `config` was built
  FlightConfig config;                     // the sample's
  std::vector<std::size_t> run_variant;    // the variant of each run, the reference first
  std::deque<MetricsAccumulator> metrics;  // per run, as the observers below
  std::deque<TrajectoryRecorder> trajectories;
  std::deque<RunClock> clocks;
  std::vector<std::vector<flight::Observer*>> observers;
  std::vector<flight::LockstepRun> runs;
  std::optional<ReferenceRecorder> reference;  // records the reference run's track
  std::optional<random::Stream> turbulence;    // the sample's stream, copied for each run
};

}  // namespace quadmc::runner
