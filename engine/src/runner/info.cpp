#include "quadmc/runner/info.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>

#include "quadmc/io/sha256.hpp"

namespace quadmc::runner {

void print_info(const io::Results& r, std::ostream& os) {
  const std::size_t V = r.variants.size();
  os << "study        " << r.study_name << "\n"
     << "format       " << io::kFormatName << " v" << r.format_version << ", numerics v"
     << r.numerics_version << ", engine " << r.engine_version << " (" << r.git_commit << ")\n"
     << "created      " << r.created_utc << "\n"
     << "seed         " << r.seed << "\n"
     << "study_sha256 " << r.study_sha256
     << (io::sha256_hex(r.study_json) == r.study_sha256
             ? ""
             : "  DAMAGED: does not match the stored study_json")
     << "\n"
     << "shard        " << r.shard << (r.complete ? "" : " (incomplete)") << "\n"
     << "samples      " << r.sample_count << "\n"
     << "variants     " << V << " (reference: " << r.variants.at(r.reference_variant).name << ")\n";
  for (const auto& v : r.variants) {
    os << "  " << v.name << ":";
    const bool f[] = {v.factors.gyro, v.factors.centripetal, v.factors.drag, v.factors.wind,
                      v.factors.rotor_inertia};
    for (std::size_t i = 0; i < kFactorNames.size(); ++i)
      if (f[i]) os << " " << kFactorNames[i];
    os << "\n";
  }
  if (!r.params.empty()) {
    os << "parameters   " << r.params.size() << "\n";
    for (const auto& p : r.params) os << "  " << p.describe << "\n";
  }
  if (const auto bad = io::damaged_samples(r); !bad.empty()) {
    os << "DAMAGED      " << bad.size() << " finished samples fail their checksum:";
    for (std::size_t i = 0; i < bad.size() && i < 20; ++i) os << " " << bad[i];
    os << (bad.size() > 20 ? " ..." : "")
       << (r.complete ? " (run the study again)\n"
                      : " (`quadmc run ... --resume` flies them again)\n");
  }
  std::uint64_t done = 0;
  std::map<std::int32_t, std::uint64_t> counts;
  for (std::uint64_t k = 0; k < r.run_count(); ++k) {
    done += r.done[k];
    if (r.done[k]) ++counts[r.status[k]];
  }
  os << "runs         " << r.run_count() << " (" << done << " done)\n";
  auto status_name = [&](std::int32_t st) {
    return st >= 0 && static_cast<std::size_t>(st) < r.status_names.size() ? r.status_names[st]
                                                                           : std::to_string(st);
  };
  for (const auto& [st, n] : counts) os << "  " << status_name(st) << ": " << n << "\n";
  char buf[128];
  // Every failed run (done, status not ok): sample, variant, status, message.
  std::uint64_t failed = 0;
  for (std::uint64_t k = 0; k < r.run_count(); ++k) failed += r.done[k] && r.status[k] != 0;
  if (failed) {
    os << "failed runs  " << failed << "\n";
    std::snprintf(buf, sizeof buf, "  %8s  %-16s %-14s ", "sample", "variant", "status");
    os << buf << "message\n";
    constexpr std::uint64_t kListed = 100;  // a terminal's worth; the report lists every one
    std::uint64_t listed = 0;
    for (std::uint64_t k = 0; k < r.run_count(); ++k) {
      if (!r.done[k] || r.status[k] == 0) continue;
      if (listed++ == kListed) {
        os << "  ... and " << failed - kListed << " more (scripts/report lists every one)\n";
        break;
      }
      std::snprintf(buf, sizeof buf, "  %8llu  %-16s %-14s ",
                    static_cast<unsigned long long>(r.sample_id[k]),
                    r.variants.at(r.variant_id[k]).name.c_str(), status_name(r.status[k]).c_str());
      os << buf << r.message[k] << "\n";
    }
  }
  // Mean of each metric per variant over done runs with status ok and a finite value.
  os << "metric means per variant (runs with status ok; failed runs and NaN values are skipped, "
        "- when none is left)\n";
  std::snprintf(buf, sizeof buf, "  %-26s", "metric");
  os << buf;
  for (const auto& v : r.variants) {
    std::snprintf(buf, sizeof buf, " %14.14s", v.name.c_str());
    os << buf;
  }
  os << "\n";
  for (std::size_t m = 0; m < r.metric_specs.size(); ++m) {
    std::snprintf(buf, sizeof buf, "  %-26s",
                  (r.metric_specs[m].name + " [" + r.metric_specs[m].units + "]").c_str());
    os << buf;
    for (std::size_t v = 0; v < V; ++v) {
      double sum = 0.0;
      std::uint64_t n = 0;
      for (std::uint64_t k = v; k < r.run_count(); k += V)
        if (r.done[k] && r.status[k] == 0 && std::isfinite(r.metrics[m][k])) {
          sum += r.metrics[m][k];
          ++n;
        }
      if (n)
        std::snprintf(buf, sizeof buf, " %14.6g", sum / static_cast<double>(n));
      else
        std::snprintf(buf, sizeof buf, " %14s", "-");
      os << buf;
    }
    os << "\n";
  }
}

}  // namespace quadmc::runner
