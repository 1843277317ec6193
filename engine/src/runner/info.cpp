#include "quadmc/runner/info.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>

namespace quadmc::runner {

void print_info(const io::Results& r, std::ostream& os) {
  const std::size_t V = r.variants.size();
  os << "study        " << r.study_name << "\n"
     << "format       " << io::kFormatName << " v" << r.format_version << ", engine "
     << r.engine_version << " (" << r.git_commit << ")\n"
     << "created      " << r.created_utc << "\n"
     << "seed         " << r.seed << "\n"
     << "study_sha256 " << r.study_sha256 << "\n"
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
  std::uint64_t done = 0;
  std::map<std::int32_t, std::uint64_t> counts;
  for (std::uint64_t k = 0; k < r.run_count(); ++k) {
    done += r.done[k];
    if (r.done[k]) ++counts[r.status[k]];
  }
  os << "runs         " << r.run_count() << " (" << done << " done)\n";
  for (const auto& [st, n] : counts) {
    const std::string name = st >= 0 && static_cast<std::size_t>(st) < r.status_names.size()
                                 ? r.status_names[st]
                                 : std::to_string(st);
    os << "  " << name << ": " << n << "\n";
  }
  // Mean of each metric per variant over done runs with status ok and a finite value.
  os << "metric means per variant (runs with status ok)\n";
  char buf[64];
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
