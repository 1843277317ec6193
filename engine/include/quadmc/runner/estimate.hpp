#pragma once
// What a study will cost on this machine, before it runs (`quadmc validate`, `quadmc run` and the
// Python module share it): wall time from a few short timed flights through the runner's own
// sample path, memory and disk from the study's counts.
// Bounded in time whatever the study (a tiny dt cannot hang validate).

#include <string>
#include <vector>

#include "quadmc/study/study.hpp"

namespace quadmc::runner {

struct Estimate {
  double per_run_s = 0;  // mean wall time of one run at full duration, one thread
  double total_s = 0;    // all runs on `threads` threads
  unsigned threads = 1;
  int timed_samples = 0;        // samples flown (all variants each) to measure
  double timed_fraction = 0;    // simulated time flown / full duration, per timed flight
  bool probe_cut = false;       // the rate probe hit its wall budget (very slow flights)
  double memory_bytes = 0;      // peak resident estimate of a run with `threads` threads
  double disk_bytes = 0;        // results file + trajectory side data
  double trajectory_bytes = 0;  // the kept trajectories' raw data (part of disk_bytes)
  double memory_available = 0, disk_available = 0;  // this machine (disk: current directory)
};

// Times up to three samples (first, middle, last) with their flights cut to fit `budget_s` of
// wall time in total, and scales by full duration / flown duration. Thread efficiency 0.98
// (docs/performance.md: 98-100 % on 2 threads).
Estimate estimate_study(const study::Study& s, unsigned threads, double budget_s = 2.0);
// Memory and disk needs only (no flights).
Estimate estimate_resources(const study::Study& s, unsigned threads);

// Problems the estimate finds: runs that would all time out; memory or disk above what this
// machine has (errors unless allow_large, then warnings). Returned as lines for the user.
struct ResourceVerdict {
  std::vector<std::string> errors, warnings;
};
ResourceVerdict judge(const study::Study& s, const Estimate& e, bool allow_large, bool timed);

std::string human_seconds(double s);
std::string human_bytes(double b);

}  // namespace quadmc::runner
