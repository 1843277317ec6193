// Comparing results: bit-for-bit differences (resume, merge, the tests), what the study
// determines (checked on resume and finalize), and the per-sample checksums of the rest.
#include <algorithm>
#include <cstring>

#include "layout.hpp"
#include "quadmc/io/sha256.hpp"

namespace quadmc::io {

std::vector<std::string> differences(const Results& a, const Results& b) {
  std::vector<std::string> d;
  auto cmp = [&](bool same, const char* what) {
    if (!same) d.push_back(what);
  };
  cmp(a.format_version == b.format_version, "format_version");
  cmp(a.numerics_version == b.numerics_version, "numerics_version");
  cmp(a.engine_version == b.engine_version, "engine_version");
  cmp(a.git_commit == b.git_commit, "git_commit");
  for (const auto& x : recomputable_differences(a, b)) d.push_back(x);
  cmp(a.status == b.status, "runs/status");
  cmp(a.message == b.message, "runs/message");
  cmp(a.done == b.done, "runs/done");
  bool same_metric_names = a.metric_specs.size() == b.metric_specs.size();
  for (std::size_t m = 0; same_metric_names && m < a.metric_specs.size(); ++m)
    if (a.metric_specs[m].name == b.metric_specs[m].name &&
        !layout::bits_equal(a.metrics[m], b.metrics[m]))
      d.push_back("metrics/" + a.metric_specs[m].name);
  return d;
}

std::vector<std::string> recomputable_differences(const Results& a, const Results& b) {
  std::vector<std::string> d;
  auto cmp = [&](bool same, const char* what) {
    if (!same) d.push_back(what);
  };
  cmp(a.study_name == b.study_name, "study_name");
  cmp(a.study_json == b.study_json, "study_json");
  cmp(a.study_sha256 == b.study_sha256, "study_sha256");
  cmp(a.study_warnings == b.study_warnings, "study_warnings");
  cmp(a.seed == b.seed, "seed");
  cmp(a.sample_count == b.sample_count, "sample_count");
  bool same_variants = a.variants.size() == b.variants.size();
  for (std::size_t v = 0; same_variants && v < a.variants.size(); ++v)
    same_variants =
        a.variants[v].name == b.variants[v].name && a.variants[v].factors == b.variants[v].factors;
  cmp(same_variants && a.reference_variant == b.reference_variant, "runs/variants");
  cmp(a.status_names == b.status_names, "runs/status names");
  cmp(a.trajectory_samples == b.trajectory_samples, "trajectory_samples");
  cmp(a.run_id == b.run_id, "runs/run_id");
  cmp(a.sample_id == b.sample_id, "runs/sample_id");
  cmp(a.variant_id == b.variant_id, "runs/variant_id");
  bool same_params = a.params.size() == b.params.size();
  for (std::size_t i = 0; same_params && i < a.params.size(); ++i)
    if (a.params[i].name != b.params[i].name || a.params[i].pointer != b.params[i].pointer ||
        a.params[i].describe != b.params[i].describe ||
        !layout::bits_equal(a.params[i].values, b.params[i].values))
      d.push_back("params/" + a.params[i].name);
  cmp(same_params, "params (names)");
  cmp(a.design_columns == b.design_columns && layout::bits_equal(a.design_points, b.design_points),
      "design/unit_point");
  bool same_specs =
      a.metric_specs.size() == b.metric_specs.size() && a.metrics.size() == b.metrics.size();
  for (std::size_t m = 0; same_specs && m < a.metric_specs.size(); ++m)
    same_specs = a.metric_specs[m].name == b.metric_specs[m].name &&
                 a.metric_specs[m].units == b.metric_specs[m].units &&
                 a.metric_specs[m].definition == b.metric_specs[m].definition;
  cmp(same_specs, "metrics (names, units, definitions)");
  return d;
}

namespace {

// The bytes /runs/checksum hashes (schemas/results.md), appended one run at a time.
class ChecksumBytes {
 public:
  ChecksumBytes(std::uint64_t sample, std::size_t runs, std::size_t metrics) {
    bytes_.reserve(sizeof sample + runs * (12 + kMessageLength + 8 * metrics));
    put(&sample, sizeof sample);
  }
  void run(std::int32_t status, double wall_time_s, const std::string& message) {
    put(&status, sizeof status);
    put(&wall_time_s, sizeof wall_time_s);
    const std::size_t n = std::min(message.size(), kMessageLength);  // stored cut at 256 bytes
    bytes_.append(message, 0, n);
    bytes_.append(kMessageLength - n, '\0');
  }
  void metric(double v) { put(&v, sizeof v); }
  std::uint64_t sum() const {
    const std::string hex = sha256_hex(bytes_);
    const std::uint64_t s = std::stoull(hex.substr(0, 16), nullptr, 16);
    return s ? s : 1;
  }

 private:
  void put(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

}  // namespace

std::uint64_t sample_checksum(const Results& r, std::uint64_t sample) {
  const std::uint64_t V = r.variants.size();
  ChecksumBytes b(sample, V, r.metrics.size());
  for (std::uint64_t k = sample * V; k < (sample + 1) * V; ++k) {
    b.run(r.status.at(k), r.wall_time_s.at(k), r.message.at(k));
    for (const auto& col : r.metrics) b.metric(col.at(k));
  }
  return b.sum();
}

std::uint64_t sample_checksum(const SampleRows& s) {
  ChecksumBytes b(s.sample, s.runs.size(), s.runs.empty() ? 0 : s.runs.front().metrics.size());
  for (const auto& run : s.runs) {
    b.run(run.status, run.wall_time_s, run.message);
    for (const double v : run.metrics) b.metric(v);
  }
  return b.sum();
}

std::vector<std::uint64_t> damaged_samples(const Results& r) {
  std::vector<std::uint64_t> out;
  if (r.format_version < 2) return out;
  const std::uint64_t V = r.variants.size();
  for (std::uint64_t k = 0; k < r.sample_count; ++k) {
    std::uint64_t ones = 0, others = 0;
    for (std::uint64_t v = 0; v < V; ++v) {
      const auto flag = r.done[k * V + v];
      ones += flag == 1;
      others += flag > 1;
    }
    if (others || (ones && ones != V) || (ones == V && r.checksum[k] != sample_checksum(r, k)))
      out.push_back(k);
  }
  return out;
}

}  // namespace quadmc::io
