#pragma once
// The results file (schemas/results.md): an in-memory image `Results` of every dataset and root
// attribute, its writer and reader, the crash-safe partial file the runner fills while it runs,
// and the comparison used by resume, merge and the tests.
//
// Rows are indexed by run_id = sample * V + variant and allocated for the whole study at start,
// so a dataset never depends on the order in which runs finished.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "quadmc/config/numerics.hpp"
#include "quadmc/config/params.hpp"
#include "quadmc/io/trajectory.hpp"

namespace quadmc::io {

inline constexpr const char* kFormatName = "quadmc-results";
// 2: numerics_version, /runs/checksum, variant names stored whole, Fletcher32 on final files,
// HDF5 1.8 object format (checksummed metadata). Version 1 files are still read.
inline constexpr std::int64_t kFormatVersion = 2;
inline constexpr std::int32_t kStatusNotRun = -1;   // row not (yet) flown: shard or partial files
inline constexpr std::size_t kMessageLength = 256;  // bytes per /runs/message entry

struct MetricSpec {
  std::string name;
  std::string units;
  std::string definition;
};

struct VariantInfo {
  std::string name;
  Factors factors;
};

struct ParamColumn {
  std::string name;
  std::string pointer;
  std::string describe;
  std::vector<double> values;  // per run
};

struct Results {
  // Root attributes.
  std::int64_t format_version = kFormatVersion;
  std::int64_t numerics_version = kNumericsVersion;  // the arithmetic that produced the numbers
  std::string engine_version, git_commit, created_utc;
  std::string study_name, study_json, study_sha256;
  // The study's validation warnings as a JSON array of {pointer, message} (what `quadmc
  // validate --warnings-json` prints; the report reads the inert parameters from it). Empty when
  // read from a file written before the attribute existed.
  std::string study_warnings;
  std::uint64_t seed = 0;
  std::string shard = "0/1";  // "K/N": which samples this file was asked to run
  bool complete = false;      // true once every requested sample is done (final files)
  // Study shape.
  std::uint64_t sample_count = 0;
  std::vector<VariantInfo> variants;
  std::uint32_t reference_variant = 0;
  std::vector<std::string> status_names;          // index = status code
  std::vector<std::uint64_t> trajectory_samples;  // samples whose trajectories are kept
  // One entry per run.
  std::vector<std::uint64_t> run_id, sample_id;
  std::vector<std::uint32_t> variant_id;
  std::vector<std::int32_t> status;
  std::vector<double> wall_time_s;
  std::vector<std::string> message;
  std::vector<std::uint8_t> done;
  std::vector<std::uint64_t> checksum;  // per sample: sample_checksum() once done, else 0
  std::vector<ParamColumn> params;
  // The design's unit-cube points, sample-major: sample_count rows of design_columns.size()
  // coordinates, one per random parameter (named). Only the morris design writes them (the report
  // rebuilds its trajectories from them); empty for other designs and older files.
  std::vector<double> design_points;
  std::vector<std::string> design_columns;
  std::vector<MetricSpec> metric_specs;
  std::vector<std::vector<double>> metrics;  // [metric][run]

  std::uint64_t run_count() const { return run_id.size(); }
  std::size_t metric_index(const std::string& name) const;  // throws if absent
  bool sample_done(std::uint64_t sample) const;             // all its runs done
};

// Allocates every per-run column for sample_count * variants rows, filled as "not run"
// (status -1, metrics NaN, done 0); run_id, sample_id, variant_id, factors filled.
void allocate_rows(Results& r);

// The checksum of one sample's rows (status, wall time, message, metrics) as stored in
// /runs/checksum: the first 8 bytes of a SHA-256, never 0 (0 marks "not written").
std::uint64_t sample_checksum(const Results& r, std::uint64_t sample);
// Done samples whose rows do not match their checksum, or whose done flags are neither all 0
// nor all 1 (empty for a version 1 file, which has no checksums).
std::vector<std::uint64_t> damaged_samples(const Results& r);

// One finished run, as the runner produces it.
struct RunRow {
  std::int32_t status = 0;
  double wall_time_s = 0.0;
  std::string message;
  std::vector<double> metrics;  // in metric_specs order
};
struct SampleRows {
  std::uint64_t sample = 0;
  std::vector<RunRow> runs;              // one per variant, in variant order
  std::vector<Trajectory> trajectories;  // empty unless the sample's trajectories are kept
  // sample_checksum(*this) computed where the sample was flown (runner::sample_function, on the
  // flying thread or MPI rank), so the one writer does not hash every row; 0: not computed (the
  // writer computes it). A wrong one is found when the file is finalized or resumed.
  std::uint64_t checksum = 0;
};
// The /runs/checksum of these rows, equal to sample_checksum(r, s.sample) once they are written
// to `r` (metrics in metric_specs order, messages cut at kMessageLength as stored).
std::uint64_t sample_checksum(const SampleRows& s);

// Where kept trajectories come from when a file is written: `group` in `file` holds sample_<K>
// groups (a partial file's side files: "/"; a results file: "/trajectories").
struct TrajectorySource {
  std::filesystem::path file;
  std::string group;
  std::string only;  // copy just this sample_<K> group (empty: every one)
};

// Writes a complete (compressed, chunked, checksummed) file, copying every sample_<K> group of
// `sources` under /trajectories. `p` must not exist. Every HDF5 failure, including the close,
// throws.
void write_results(const std::filesystem::path& p, const Results& r,
                   std::span<const TrajectorySource> sources = {});
// write_results to `out`.tmp, read it back and compare with `r`, fsync, rename to `out`, fsync
// the directory: `out` is either absent, its old self, or complete and verified.
void write_results_durably(const std::filesystem::path& out, const Results& r,
                           std::span<const TrajectorySource> sources = {});
// Reads every dataset and attribute, checking every dataset's shape against the file's
// sample_count and variant_count. Refuses other formats and unknown format versions.
Results read_results(const std::filesystem::path& p);
// Reads `p` (and its kept trajectories, and a partial's side files) in a child process first:
// throws if that crashes (damaged HDF5 metadata or heap the library does not check), so that no
// input file crashes a command. Call it on files given by the user, before threads start.
void probe_results(const std::filesystem::path& p);
// Reads one kept sample's trajectories from a results file.
std::vector<Trajectory> read_trajectories(const std::filesystem::path& p, std::uint64_t sample);

// The names of the datasets (and deterministic attributes) that differ, bit for bit, between
// two results. Excludes what is non-deterministic by nature: wall_time_s (and the checksums that
// cover it), created_utc, and the file's shard/complete labels (schemas/results.md).
std::vector<std::string> differences(const Results& a, const Results& b);
// What a stored file says that the study itself determines (study text and fingerprint, seed,
// shape, variants, ids, parameter values, metric and status names), compared with `expected`
// built from the study: the names of what differs.
std::vector<std::string> recomputable_differences(const Results& stored, const Results& expected);

// NAME.h5.partial while a study runs: the final layout but contiguous, allocated and filled at
// creation (crash-safe: later writes touch raw data only), with kept trajectories in a side
// directory NAME.h5.partial.d/ of whole files renamed into place. A batch is written data first,
// flushed and fsynced, then its /runs/done flags, flushed to the operating system: a done flag is
// never set before its rows and their checksum, and everything write() took survives the process
// being killed. The flags reach the disk with the next write's fsync, an empty write(), or
// close(): one fsync per batch, and the runner's batch loops give an empty write within
// --flush-every's seconds of the last one (a power loss loses at most that).
class PartialFile {
 public:
  // Creates `partial` (via a temporary file renamed into place) from a skeleton with rows
  // allocated.
  static PartialFile create(const std::filesystem::path& partial, const Results& skeleton);
  // Reopens an existing partial file for resuming. With `expected` (the skeleton built from the
  // study), what the study determines is checked against it and taken from it (damage is
  // listed in repaired()), and done samples whose rows fail their checksum are marked not done
  // (listed in refly()), so resuming flies them again.
  static PartialFile open(const std::filesystem::path& partial, const Results* expected = nullptr);

  const Results& contents() const { return r_; }
  const std::vector<std::string>& repaired() const { return repaired_; }
  const std::vector<std::uint64_t>& refly() const { return refly_; }
  // Writes a batch (any samples, any order; runs of consecutive samples are one HDF5 write per
  // dataset). An empty batch fsyncs the done flags of the previous one, if not yet on disk.
  void write(std::span<const SampleRows> batch);
  // Writes the final file `out` (write_results_durably) from what is on disk (its checksums
  // verified) and, for what the study determines, from the skeleton; then removes the partial
  // file and its side directory. The object is unusable afterwards.
  void finalize(const std::filesystem::path& out);
  void close();

  static std::filesystem::path side_dir(const std::filesystem::path& partial);
  // Writes one sample's kept trajectories as the side file side_dir/sample_<K>.h5 (temporary +
  // rename). write() does this for samples that carry trajectories; an MPI worker rank calls it
  // itself before sending the rows, so compression runs on every rank instead of on the writer.
  static void write_side_file(const std::filesystem::path& partial, std::uint64_t sample,
                              std::span<const Trajectory> trajectories);
  static std::filesystem::path side_file(const std::filesystem::path& partial,
                                         std::uint64_t sample);

 private:
  // The datasets write() fills, opened once for the file's lifetime, not once per batch.
  struct Datasets {
    h5::Handle status, wall_time_s, message, done, checksum, message_type;
    std::vector<h5::Handle> metrics;  // in metric_specs order
  };
  PartialFile(std::filesystem::path p, Results r, h5::Handle f);
  std::filesystem::path path_;
  Results r_;
  h5::Handle file_;
  Datasets sets_;          // after file_: closed before it (a file with open objects cannot close)
  bool unsynced_ = false;  // done flags flushed to the operating system, not yet fsynced
  // Per sample: its /runs/message rows are all NUL on disk (a created file's fill, or written
  // empty since). False for every sample of a reopened file: a damaged or re-flown sample's old
  // message is overwritten.
  std::vector<bool> blank_messages_;
  std::vector<std::string> repaired_;
  std::vector<std::uint64_t> refly_;
};

// Several shard files of one study -> one file equal to the single-machine file. Throws unless
// every input is complete (not a .partial) and undamaged, they share the study (sha256) and the
// engine build, their done runs do not overlap, and together cover every run.
void merge_results(std::span<const std::filesystem::path> inputs, const std::filesystem::path& out);

}  // namespace quadmc::io
