// The in-memory image of a results file: indexing and row allocation.
#include "quadmc/io/results.hpp"

#include <limits>
#include <stdexcept>

namespace quadmc::io {

std::size_t Results::metric_index(const std::string& name) const {
  for (std::size_t m = 0; m < metric_specs.size(); ++m)
    if (metric_specs[m].name == name) return m;
  throw std::out_of_range("no metric named " + name);
}

bool Results::sample_done(std::uint64_t sample) const {
  const std::size_t V = variants.size();
  for (std::size_t v = 0; v < V; ++v)
    if (!done.at(sample * V + v)) return false;
  return true;
}

void allocate_rows(Results& r) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const std::uint64_t V = r.variants.size();
  std::uint64_t n = 0;
  if (__builtin_mul_overflow(r.sample_count, V, &n))
    throw std::invalid_argument("sample_count x variants overflows");
  r.run_id.resize(n);
  r.sample_id.resize(n);
  r.variant_id.resize(n);
  for (std::uint64_t k = 0; k < n; ++k) {
    r.run_id[k] = k;
    r.sample_id[k] = k / V;
    r.variant_id[k] = static_cast<std::uint32_t>(k % V);
  }
  r.status.assign(n, kStatusNotRun);
  r.wall_time_s.assign(n, kNaN);
  r.message.assign(n, "");
  r.done.assign(n, 0);
  r.checksum.assign(r.sample_count, 0);
  r.metrics.assign(r.metric_specs.size(), std::vector<double>(n, kNaN));
  for (auto& p : r.params)
    if (p.values.size() != n) throw std::invalid_argument("parameter column " + p.name + " size");
}

}  // namespace quadmc::io
