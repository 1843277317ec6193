#pragma once
// A uniform integer in 0..n-1 from a stream, as the designs draw their permutations.
#include <cstdint>

#include "quadmc/random/stream.hpp"

namespace quadmc::study::detail {

// floor(u n) with 53-bit u: bias below 2^-53 n, deterministic everywhere.
inline std::uint64_t below(random::Stream& s, std::uint64_t n) {
  const auto k = static_cast<std::uint64_t>(s.uniform() * static_cast<double>(n));
  return k < n ? k : n - 1;
}

}  // namespace quadmc::study::detail
