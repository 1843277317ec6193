#pragma once
// Counter-based random stream (Philox4x64-10, Random123). A stream is a pure function of
// (study seed, sample index, purpose): no state is shared between runs, threads or shards,
// so a run's numbers never depend on scheduling (OpenMC's per-particle streams).
// The mapping to uniform and normal deviates is the project's own code (std:: distributions
// differ between standard libraries); changing it changes results and the results format version.

#include <cstdint>

#include <Random123/philox.h>

namespace quadmc::random {

// Distinct purposes get disjoint streams for the same sample.
// lhs_permutation/lhs_jitter: the Latin hypercube's per-dimension permutations and per-row offsets;
// sobol_scramble: the scrambling matrices and shifts of a scrambled Sobol design.
enum class Purpose : std::uint64_t {
  parameters = 1,
  turbulence = 2,
  bootstrap = 3,
  lhs_permutation = 4,
  lhs_jitter = 5,
  sobol_scramble = 6,
  morris = 7,
  test = 99
};

class Stream {
 public:
  Stream(std::uint64_t seed, std::uint64_t sample, Purpose purpose) noexcept
      : key_{{seed, sample}}, purpose_(static_cast<std::uint64_t>(purpose)) {}

  // Next raw 64-bit word.
  std::uint64_t next_u64() noexcept {
    if (lane_ == 4) refill();
    return block_.v[lane_++];
  }
  // Uniform on [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  // Uniform on (0, 1): never 0, for logarithms.
  // The top word would round (2^53 - 1 + 0.5) up to exactly 1: it maps to 1 - 2^-53 instead,
  // which changes no other value.
  double uniform_open() noexcept {
    const double u = (static_cast<double>(next_u64() >> 11) + 0.5) * 0x1.0p-53;
    return u < 1.0 ? u : 0x1.fffffffffffffp-1;
  }
  // Standard normal deviate (Box-Muller, both values used in turn).
  double normal() noexcept;

  std::uint64_t words_drawn() const noexcept { return counter_ * 4 - (4 - lane_); }

 private:
  void refill() noexcept {
    r123::Philox4x64::ctr_type ctr{{purpose_, counter_, 0, 0}};
    block_ = r123::Philox4x64()(ctr, key_);
    ++counter_;
    lane_ = 0;
  }

  r123::Philox4x64::key_type key_;
  std::uint64_t purpose_;
  std::uint64_t counter_ = 0;
  r123::Philox4x64::ctr_type block_{};
  unsigned lane_ = 4;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace quadmc::random
