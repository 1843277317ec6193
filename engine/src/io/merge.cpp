// quadmc merge: shard files of one study -> the single-machine file.
#include <algorithm>

#include "layout.hpp"

namespace quadmc::io {
namespace fs = std::filesystem;

void merge_results(std::span<const fs::path> inputs, const fs::path& out) {
  if (inputs.empty()) throw std::invalid_argument("merge: no input files");
  std::vector<Results> in;
  for (const auto& p : inputs) {
    probe_results(p);
    in.push_back(read_results(p));
    if (!in.back().complete)
      throw std::runtime_error("merge: " + p.string() +
                               " is incomplete (an interrupted or running shard): finish it with "
                               "`quadmc run ... --resume` first");
    if (const auto bad = damaged_samples(in.back()); !bad.empty())
      throw std::runtime_error(
          "merge: " + p.string() + " is damaged: " + std::to_string(bad.size()) +
          " samples fail their checksum (first: " + std::to_string(bad.front()) +
          "); run that shard again");
  }
  Results m = in[0];
  for (std::size_t i = 1; i < in.size(); ++i) {
    if (in[i].study_sha256 != m.study_sha256)
      throw std::runtime_error("merge: " + inputs[i].string() + " comes from another study (" +
                               in[i].study_sha256 + " vs " + m.study_sha256 + ")");
    if (in[i].run_count() != m.run_count() || in[i].git_commit != m.git_commit ||
        in[i].engine_version != m.engine_version || in[i].numerics_version != m.numerics_version ||
        !recomputable_differences(in[i], m).empty())
      throw std::runtime_error("merge: " + inputs[i].string() +
                               " was written by another engine build or has another shape");
  }
  const std::uint64_t n = m.run_count();
  const std::uint64_t V = m.variants.size();
  std::vector<int> owner(n, -1);
  for (std::size_t i = 0; i < in.size(); ++i)
    for (std::uint64_t k = 0; k < n; ++k)
      if (in[i].done[k]) {
        if (owner[k] >= 0)
          throw std::runtime_error("merge: run " + std::to_string(k) + " is in both " +
                                   inputs[owner[k]].string() + " and " + inputs[i].string());
        owner[k] = static_cast<int>(i);
      }
  std::uint64_t missing = 0, first_missing = 0;
  for (std::uint64_t k = 0; k < n; ++k)
    if (owner[k] < 0 && missing++ == 0) first_missing = k;
  if (missing)
    throw std::runtime_error("merge: " + std::to_string(missing) +
                             " runs are in no input (first: run " + std::to_string(first_missing) +
                             ", sample " + std::to_string(first_missing / V) + ")");
  for (std::uint64_t k = 0; k < n; ++k) {
    const Results& s = in[static_cast<std::size_t>(owner[k])];
    m.status[k] = s.status[k];
    m.wall_time_s[k] = s.wall_time_s[k];
    m.message[k] = s.message[k];
    m.done[k] = 1;
    for (std::size_t j = 0; j < m.metrics.size(); ++j) m.metrics[j][k] = s.metrics[j][k];
  }
  // The inputs' checksums were verified above; the merged rows are theirs, so are the sums
  // (computed afresh: version 1 inputs have none).
  m.format_version = kFormatVersion;
  m.checksum.assign(m.sample_count, 0);
  for (std::uint64_t k = 0; k < m.sample_count; ++k) m.checksum[k] = sample_checksum(m, k);
  m.shard = "0/1";
  m.complete = true;
  m.created_utc = layout::now_utc();
  // Kept trajectories in sample order, as a single-machine run writes them.
  std::vector<std::pair<std::uint64_t, TrajectorySource>> found;
  for (const auto& p : inputs) {
    h5::Handle f = h5::open_file(p, false);
    h5::Handle g = h5::open_group(f, "trajectories");
    for (const auto& name : h5::child_names(g))
      if (name.rfind("sample_", 0) == 0)
        found.push_back({std::stoull(name.substr(7)), {p, "/trajectories", name}});
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<TrajectorySource> sources;
  for (auto& [k, src] : found) sources.push_back(std::move(src));
  write_results_durably(out, m, sources);
}

}  // namespace quadmc::io
