#include "quadmc/runner/study_runner.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "quadmc/flight/flight.hpp"
#include "quadmc/io/durable.hpp"
#include "quadmc/io/sha256.hpp"
#include "quadmc/runner/batch.hpp"
#include "quadmc/runner/sample_flight.hpp"
#include "quadmc/version.hpp"

namespace quadmc::runner {
namespace fs = std::filesystem;
namespace {

// A failure of the results file (not of a flight) while the batch runs.
struct WriteFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

fs::path partial_path(const fs::path& output) {
  return fs::path(output.string() + ".partial");
}

std::vector<std::size_t> selected_metrics(const study::Study& s) {
  std::vector<std::size_t> idx;
  if (s.outputs.metrics.empty())
    for (std::size_t m = 0; m < kMetricCount; ++m) idx.push_back(m);
  else
    for (const auto& name : s.outputs.metrics) idx.push_back(metric_by_name(name));
  return idx;
}

io::Results make_skeleton(const study::Study& s, const Shard& shard) {
  io::Results r;
  r.engine_version = kEngineVersion;
  r.git_commit = kGitCommit;
  r.study_name = s.name;
  r.study_json = s.canonical.dump();
  r.study_sha256 = io::sha256_hex(r.study_json);
  nlohmann::json warnings = nlohmann::json::array();
  for (const auto& w : s.warnings)
    warnings.push_back({{"pointer", w.pointer}, {"message", w.message}});
  r.study_warnings = warnings.dump();
  r.numerics_version = kNumericsVersion;
  r.seed = s.seed;
  r.shard = shard.str();
  r.sample_count = s.sample_count();
  for (const auto& v : s.variants) r.variants.push_back({v.name, v.factors});
  r.reference_variant = static_cast<std::uint32_t>(s.reference_variant);
  for (const char* n : flight::kStatusNames) r.status_names.emplace_back(n);
  r.trajectory_samples = s.outputs.trajectory_samples;
  for (const auto m : selected_metrics(s)) r.metric_specs.push_back(metric_specs()[m]);
  const std::uint64_t V = s.variants.size();
  for (const auto& p : s.parameters) r.params.push_back({p.name, p.pointer, p.describe(), {}});
  for (auto& p : r.params) p.values.reserve(r.sample_count * V);
  for (std::uint64_t k = 0; k < r.sample_count; ++k) {
    const auto values = study::sample_values(s, k);
    for (std::size_t j = 0; j < r.params.size(); ++j)
      r.params[j].values.insert(r.params[j].values.end(), V, values.at(j));
  }
  if (s.design && s.design->kind() == study::DesignKind::morris) {
    for (const auto i : s.random_parameters) r.design_columns.push_back(s.parameters[i].name);
    for (std::uint64_t k = 0; k < r.sample_count; ++k) {
      const auto u = study::unit_point(s, k);
      r.design_points.insert(r.design_points.end(), u.begin(), u.end());
    }
  }
  io::allocate_rows(r);
  return r;
}

namespace {

// What sample_function and group_function share: the study, the options of each sample, and
// what is done to a sample's rows on the flying thread.
struct Flyer {
  const study::Study& s;
  const std::atomic<bool>* interrupt;
  flight::Simd simd;
  std::vector<std::size_t> metric_idx;
  std::vector<bool> keep;
  tbb::enumerable_thread_specific<SampleScratch> scratch;

  Flyer(const study::Study& st, const std::atomic<bool>* stop, flight::Simd level)
      : s(st),
        interrupt(stop),
        simd(level),
        metric_idx(selected_metrics(st)),
        keep(st.sample_count(), false) {
    for (const auto k : s.outputs.trajectory_samples)
      if (k < keep.size()) keep[k] = true;
  }
  SampleOptions options(std::uint64_t k) const {
    SampleOptions so;
    so.keep_trajectories = keep[k];
    so.decimation = s.outputs.trajectory_decimation;
    so.run_time_limit_s = s.outputs.run_time_limit_s;
    so.interrupt = interrupt;
    so.simd = simd;
    return so;
  }
  void finish(io::SampleRows& rows) const {
    for (auto& run : rows.runs) {
      std::vector<double> sel;
      for (const auto m : metric_idx) sel.push_back(run.metrics[m]);
      run.metrics = std::move(sel);
    }
    // Hashed here, on the flying thread (or rank), not by the one writer (docs/cluster.md).
    rows.checksum = io::sample_checksum(rows);
  }
};

}  // namespace

SampleFunction sample_function(const study::Study& s, const std::atomic<bool>* interrupt,
                               flight::Simd simd) {
  auto f = std::make_shared<Flyer>(s, interrupt, simd);
  return [f](std::uint64_t k) -> std::optional<io::SampleRows> {
    auto rows = fly_sample(f->s, k, f->options(k), f->scratch.local());
    if (rows) f->finish(*rows);
    return rows;
  };
}

GroupFunction group_function(const study::Study& s, const std::atomic<bool>* interrupt,
                             flight::Simd simd) {
  auto f = std::make_shared<Flyer>(s, interrupt, simd);
  return [f](std::span<const std::uint64_t> samples) {
    std::vector<SampleOptions> so;
    for (const auto k : samples) so.push_back(f->options(k));
    auto rows = fly_samples(f->s, samples, so, f->scratch.local());
    for (auto& r : rows)
      if (r) f->finish(*r);
    return rows;
  };
}

void set_grouping(BatchOptions& bo, const study::Study& s, const std::atomic<bool>* interrupt,
                  flight::Simd simd) {
  bo.group = samples_per_batch(s, simd);
  if (bo.group > 1) bo.fly_group = group_function(s, interrupt, simd);
}

// Refuses an output path that cannot work before anything flies: empty, a directory, a name
// ending in '/', a missing or unwritable directory.
void check_output_path(const fs::path& out) {
  if (out.empty())
    throw std::runtime_error("-o is empty: give the results file to write (NAME.h5)");
  if (!out.has_filename() || out.filename() == "." || out.filename() == "..")
    throw std::runtime_error("-o " + out.string() + " names a directory, not a file (NAME.h5)");
  std::error_code ec;
  if (fs::is_directory(out, ec))
    throw std::runtime_error("-o " + out.string() + " is a directory: give a file name (NAME.h5)");
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(dir, ec))
    throw std::runtime_error("-o " + out.string() + ": directory " + dir.string() +
                             " does not exist: create it first");
  if (access(dir.c_str(), W_OK | X_OK) != 0)
    throw std::runtime_error("-o " + out.string() + ": cannot write in " + dir.string() + " (" +
                             std::strerror(errno) + ")");
}

RunReport run_study(const study::Study& s, const RunOptions& o) {
  std::ostream& log = o.log ? *o.log : std::cerr;
  check_output_path(o.output);
  const fs::path partial = partial_path(o.output);
  RunReport report;
  // Held until this returns: no other run writes NAME.h5 or its partial meanwhile.
  const io::OutputLock lock(o.output);
  const io::Results skeleton = make_skeleton(s, o.shard);

  if (fs::exists(o.output) && !o.force) {
    if (o.resume && !fs::exists(partial)) {
      io::probe_results(o.output);
      const auto done = io::read_results(o.output);
      if (done.study_sha256 != skeleton.study_sha256)
        throw std::runtime_error(o.output.string() +
                                 " is the complete result of another study (study_sha256 " +
                                 done.study_sha256 + ", this study " + skeleton.study_sha256 +
                                 "): choose another -o, or --force to replace it");
      if (done.shard != skeleton.shard)
        throw std::runtime_error(o.output.string() + " is shard " + done.shard + ", not " +
                                 skeleton.shard + ": choose another -o");
      log << o.output.string() << " is already complete: nothing to resume\n";
      return report;
    }
    if (!o.resume)
      throw std::runtime_error(o.output.string() +
                               " exists: use --force to replace it, or choose another -o");
  }
  std::optional<io::PartialFile> file;
  if (fs::exists(partial)) {
    if (o.resume) {
      io::probe_results(partial);
      file.emplace(io::PartialFile::open(partial, &skeleton));
      const auto disk = io::read_results(partial);
      if (disk.study_sha256 != skeleton.study_sha256 && disk.study_json != skeleton.study_json)
        throw std::runtime_error(partial.string() + " belongs to another study (study_sha256 " +
                                 disk.study_sha256 + ", this study " + skeleton.study_sha256 +
                                 "): use --force to start over");
      if (disk.shard != skeleton.shard)
        throw std::runtime_error(partial.string() + " was started as shard " + disk.shard +
                                 ", not " + skeleton.shard);
      if (disk.git_commit != skeleton.git_commit ||
          disk.engine_version != skeleton.engine_version ||
          disk.numerics_version != skeleton.numerics_version)
        throw std::runtime_error(partial.string() + " was started by engine " +
                                 disk.engine_version + " (" + disk.git_commit + ", numerics " +
                                 std::to_string(disk.numerics_version) +
                                 "); resuming with another build would mix results: use --force "
                                 "to start over");
      for (const auto& what : file->repaired())
        log << partial.string() << ": " << what << " was damaged; taken from the study instead\n";
      if (!file->refly().empty()) {
        log << partial.string() << ": " << file->refly().size()
            << " finished samples are damaged (checksum or side file) and fly again:";
        for (std::size_t i = 0; i < file->refly().size() && i < 20; ++i)
          log << " " << file->refly()[i];
        log << (file->refly().size() > 20 ? " ...\n" : "\n");
      }
    } else if (o.force) {
      io::durable_remove(partial);
      io::durable_remove(io::PartialFile::side_dir(partial));
    } else {
      throw std::runtime_error(partial.string() +
                               " exists (an interrupted run): use --resume to continue it or "
                               "--force to start over");
    }
  }
  if (!file) {
    try {
      file.emplace(io::PartialFile::create(partial, skeleton));
    } catch (const std::exception& e) {
      throw std::runtime_error("cannot create " + partial.string() + ": " + e.what() +
                               "\nnothing was flown: free space (or fix the cause) and run again");
    }
  }

  std::vector<std::uint64_t> todo;
  for (const auto k : shard_samples(o.shard, s.sample_count())) {
    ++report.samples_total;
    if (file->contents().sample_done(k))
      ++report.samples_skipped;
    else
      todo.push_back(k);
  }
  if (report.samples_skipped)
    log << "resuming " << partial.string() << ": " << report.samples_skipped << " of "
        << report.samples_total << " samples already done\n";

  SampleFunction fly = sample_function(s, o.interrupt, o.simd);
  Sink sink = [&](std::span<const io::SampleRows> batch) {
    try {
      file->write(batch);
    } catch (const std::exception& e) {
      throw WriteFailure(e.what());
    }
  };
  BatchOptions bo;
  bo.threads = o.threads;
  bo.flush_samples = o.flush_samples;
  bo.flush_seconds = o.flush_seconds;
  bo.interrupt = o.interrupt;
  set_grouping(bo, s, o.interrupt, o.simd);
  Progress progress(o.progress, todo.size() * s.variants.size(), log);
  if (o.on_progress) progress.listen(o.on_progress);
  const auto write_failed = [&](const std::exception& e) {
    return std::runtime_error("cannot write results: " + std::string(e.what()) +
                              "\nthe samples finished before this are kept in " + partial.string() +
                              ": free space (or fix the cause) and run again with --resume");
  };
  BatchSummary b;
  try {
    b = (o.batch ? o.batch : run_batch)(todo, fly, sink, bo, &progress);
  } catch (const WriteFailure& e) {
    file.reset();  // closes what can be closed; the partial stays as its last flush left it
    throw write_failed(e);
  }
  report.runs_done = b.runs_done;
  for (const auto k : shard_samples(o.shard, s.sample_count()))
    for (std::size_t v = 0; v < s.variants.size(); ++v) {
      const auto st = file->contents().status[k * s.variants.size() + v];
      if (st != 0 && st != io::kStatusNotRun) ++report.runs_failed;
    }
  if (b.interrupted) {
    file->close();
    report.interrupted = true;
    report.partial = partial;
    return report;
  }
  try {
    file->finalize(o.output);
  } catch (const std::exception& e) {
    throw write_failed(e);
  }
  return report;
}

}  // namespace quadmc::runner
