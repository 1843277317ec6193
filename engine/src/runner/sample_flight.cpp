#include "quadmc/runner/sample_flight.hpp"

#include <deque>
#include <exception>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "quadmc/flight/lockstep.hpp"
#include "sample_job.hpp"

namespace quadmc::runner {

std::vector<std::optional<io::SampleRows>> fly_samples(const study::Study& s,
                                                       std::span<const std::uint64_t> samples,
                                                       std::span<const SampleOptions> options,
                                                       SampleScratch& scratch) {
  const std::size_t n = samples.size();
  if (options.size() != n) throw std::invalid_argument("fly_samples: one SampleOptions per sample");
  if (scratch.references.size() < n) scratch.references.resize(n);
  std::deque<SampleJob> jobs(n);
  std::vector<flight::LockstepGroup> groups;
  std::vector<std::size_t> flown;  // the jobs behind groups
  for (std::size_t j = 0; j < n; ++j) {
    jobs[j].prepare(s, samples[j], options[j], scratch.references[j]);
    if (!jobs[j].flies) continue;
    groups.push_back({&jobs[j].config, jobs[j].runs, &*jobs[j].turbulence});
    flown.push_back(j);
  }
  const flight::Simd simd =
      !options.empty() && options[0].simd ? *options[0].simd : flight::simd_level();
  std::vector<std::vector<flight::Outcome>> outcomes = flight::fly_lockstep(groups, simd);
  std::vector<std::optional<io::SampleRows>> out(n);
  if (n > 0 && options[0].interrupt && options[0].interrupt->load()) return out;  // all nullopt
  for (std::size_t g = 0; g < flown.size(); ++g)
    jobs[flown[g]].finish(s, options[flown[g]], outcomes[g]);
  for (std::size_t j = 0; j < n; ++j) out[j] = std::move(jobs[j].rows);
  return out;
}

std::optional<io::SampleRows> fly_sample(const study::Study& s, std::uint64_t sample,
                                         const SampleOptions& options, SampleScratch& scratch) {
  return std::move(fly_samples(s, std::span<const std::uint64_t>(&sample, 1),
                               std::span<const SampleOptions>(&options, 1), scratch)[0]);
}

std::size_t samples_per_batch(const study::Study& s, flight::Simd simd) {
  const std::size_t V = s.variants.size();
  std::size_t lanes = 1;
  try {
    lanes = static_cast<std::size_t>(flight::lockstep_lanes(s.base, simd));
  } catch (const std::exception&) {
    return 1;
  }
  if (lanes <= 1 || V == 0) return 1;
  return lanes / std::gcd(lanes, V);
}

}  // namespace quadmc::runner
