#pragma once
// `quadmc rerun`: rebuild the study from the canonical JSON stored in a results file, fly one
// sample again (every variant, or one plus its reference), check every stored metric bit for bit,
// and write the full trajectories.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace quadmc::runner {

struct RerunOptions {
  std::uint64_t sample = 0;
  std::optional<std::string> variant;            // empty: every variant
  std::filesystem::path output;                  // results-format file with the trajectories
  std::optional<std::filesystem::path> csv_dir;  // also one CSV per variant
  int decimation = 1;                            // 1: every integrator step
  bool force = false;                            // replace an existing output
};

struct RerunReport {
  std::vector<std::string> compared;    // variant names checked
  std::vector<std::string> mismatches;  // "variant metric: stored X, rerun Y" (and status)
};

// Throws std::runtime_error when the file, sample or variant is unusable.
RerunReport rerun(const std::filesystem::path& results, const RerunOptions& options);

}  // namespace quadmc::runner
