#pragma once
// `quadmc rerun`: rebuild the study from the canonical JSON stored in a results file, fly one
// sample again (every variant, or one plus its reference), check every stored metric, and write
// the full trajectories.
//
// Numerics policy (schemas/results.md): a file written by this engine's numerics version
// (kNumericsVersion) is checked bit for bit; a file of another version (a file without the
// attribute is version 1) is checked within kCrossNumericsRelative / kCrossNumericsAbsolute,
// and the report says so.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace quadmc::runner {

// |stored - rerun| <= kCrossNumericsRelative * max(|stored|, |rerun|) + kCrossNumericsAbsolute:
// the numerics changes the policy allows (another evaluation of pow, reciprocals instead of
// divisions, fewer square roots) move each operation by an ulp or so (1e-16 relative); a stable
// closed-loop flight damps such differences, and 1e-6 leaves ten orders of magnitude for their
// growth while any change of the model itself moves metrics by far more. The absolute term
// covers metrics that are zero in exact arithmetic (difference metrics of nearly identical
// variants). Flights that ride a voltage limit are round-off sensitive (docs/metrics.md) and may
// exceed it: they are reported, not hidden.
inline constexpr double kCrossNumericsRelative = 1e-6;
inline constexpr double kCrossNumericsAbsolute = 1e-9;

struct RerunOptions {
  std::uint64_t sample = 0;
  std::optional<std::string> variant;            // empty: every variant
  std::filesystem::path output;                  // results-format file with the trajectories
  std::optional<std::filesystem::path> csv_dir;  // also one CSV per variant
  int decimation = 1;                            // 1: every integrator step
  bool force = false;                            // replace an existing output
};

struct RerunReport {
  std::int64_t stored_numerics = 0;     // the file's numerics_version
  bool bit_exact = true;                // false: compared within the cross-numerics tolerance
  std::vector<std::string> compared;    // variant names checked
  std::vector<std::string> mismatches;  // "variant metric: stored X, rerun Y" (and status)
};

// Throws std::runtime_error when the file, sample or variant is unusable.
RerunReport rerun(const std::filesystem::path& results, const RerunOptions& options);

}  // namespace quadmc::runner
