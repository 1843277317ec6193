#include "quadmc/runner/rerun.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "quadmc/config/numerics.hpp"
#include "quadmc/io/durable.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/io/sha256.hpp"
#include "quadmc/runner/metrics.hpp"
#include "quadmc/runner/sample_flight.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::runner {
namespace fs = std::filesystem;
namespace {

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool within_tolerance(double stored, double rerun) {
  if (std::isnan(stored) || std::isnan(rerun)) return std::isnan(stored) && std::isnan(rerun);
  if (stored == rerun) return true;  // also equal infinities
  return std::fabs(stored - rerun) <=
         kCrossNumericsRelative * std::max(std::fabs(stored), std::fabs(rerun)) +
             kCrossNumericsAbsolute;
}

}  // namespace

RerunReport rerun(const fs::path& results, const RerunOptions& o) {
  if (o.output.empty()) throw std::runtime_error("-o is empty: give the file to write");
  const io::OutputLock lock(o.output);
  if (fs::exists(o.output) && !o.force)
    throw std::runtime_error(o.output.string() + " exists: use --force to replace it");
  io::probe_results(results);
  const io::Results stored = io::read_results(results);
  const std::uint64_t k = o.sample;
  if (k >= stored.sample_count)
    throw std::runtime_error("sample " + std::to_string(k) + " is not in the study (it has " +
                             std::to_string(stored.sample_count) + " samples)");
  if (!stored.sample_done(k))
    throw std::runtime_error("sample " + std::to_string(k) + " was not run in " + results.string() +
                             " (another shard, or an unfinished run)");
  const auto damaged = io::damaged_samples(stored);
  const bool sample_damaged = std::find(damaged.begin(), damaged.end(), k) != damaged.end();
  // A study stored before numerics version 3 has no metric windows: its metrics were the whole
  // phases, i.e. all windows 0 (docs/metrics.md, "Windows"); its canonical form had no such key.
  nlohmann::json stored_study = nlohmann::json::parse(stored.study_json);
  const bool no_windows = stored_study.contains("base") && stored_study["base"].is_object() &&
                          !stored_study["base"].contains("metrics");
  if (no_windows)
    stored_study["base"]["metrics"] = {
        {"window_start", 0.0}, {"hover_window_start", 0.0}, {"maneuver_skip", 0.0}};
  const study::Study s = study::parse_study(stored_study);
  nlohmann::json rebuilt = s.canonical;
  if (no_windows) rebuilt["base"].erase("metrics");
  if (io::sha256_hex(rebuilt.dump()) != stored.study_sha256)
    throw std::runtime_error("the study stored in " + results.string() +
                             " does not rebuild to the same canonical form (engine changed?)");
  const std::size_t V = s.variants.size();
  std::vector<bool> wanted(V, !o.variant);
  if (o.variant) wanted.at(s.variant_index(*o.variant)) = true;

  SampleOptions so;
  so.keep_trajectories = true;
  so.decimation = o.decimation;
  so.run_time_limit_s = s.outputs.run_time_limit_s;
  so.variants = wanted;
  // The scalar path (flight::fly): a rerun also checks the lockstep kernel that wrote the file.
  so.simd = flight::Simd::scalar;
  SampleScratch scratch;
  auto rows = fly_sample(s, k, so, scratch);
  if (!rows) throw std::runtime_error("rerun interrupted");

  RerunReport report;
  report.stored_numerics = stored.numerics_version;
  report.bit_exact = stored.numerics_version == kNumericsVersion;
  if (sample_damaged)
    report.mismatches.push_back("sample " + std::to_string(k) +
                                ": the stored rows fail their checksum (damaged or edited file)");
  const auto same = [&](double a, double b) {
    return report.bit_exact ? same_bits(a, b) : within_tolerance(a, b);
  };
  std::vector<std::size_t> idx;
  for (const auto& spec : stored.metric_specs) idx.push_back(metric_by_name(spec.name));
  for (std::size_t v = 0; v < V; ++v) {
    auto& run = rows->runs[v];
    std::vector<double> sel;
    for (const auto m : idx) sel.push_back(run.status == io::kStatusNotRun ? NAN : run.metrics[m]);
    run.metrics = std::move(sel);
    if (!wanted[v]) continue;
    const std::uint64_t row = k * V + v;
    const std::string& name = s.variants[v].name;
    report.compared.push_back(name);
    if (run.status != stored.status[row])
      report.mismatches.push_back(name + " status: stored " + std::to_string(stored.status[row]) +
                                  ", rerun " + std::to_string(run.status));
    for (std::size_t m = 0; m < idx.size(); ++m)
      if (!same(stored.metrics[m][row], run.metrics[m]))
        report.mismatches.push_back(name + " " + stored.metric_specs[m].name + ": stored " +
                                    exact(stored.metrics[m][row]) + ", rerun " +
                                    exact(run.metrics[m]));
  }

  // The output is a results file holding this sample's rows and full trajectories.
  io::Results out = stored;
  out.format_version = io::kFormatVersion;
  out.numerics_version = kNumericsVersion;  // flown now, by this engine
  out.shard = "rerun of sample " + std::to_string(k);
  out.created_utc.clear();
  out.trajectory_samples = {k};
  io::allocate_rows(out);
  const fs::path partial(o.output.string() + ".partial");
  io::durable_remove(partial);
  io::durable_remove(io::PartialFile::side_dir(partial));
  {
    auto f = io::PartialFile::create(partial, out);
    const io::SampleRows batch[] = {*rows};
    f.write(batch);
    f.finalize(o.output);
  }
  if (o.csv_dir) {
    fs::create_directories(*o.csv_dir);
    for (const auto& t : rows->trajectories)
      io::write_csv(*o.csv_dir / ("sample_" + std::to_string(k) + "_" + t.variant + ".csv"), t);
  }
  return report;
}

}  // namespace quadmc::runner
