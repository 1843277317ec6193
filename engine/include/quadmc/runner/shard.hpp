#pragma once
// --shard K/N: sample k belongs to shard K of N when k % N == K. Deterministic and independent of
// the machine, so N machines each run one shard and `quadmc merge` reassembles the study.

#include <cstdint>
#include <string>
#include <vector>

namespace quadmc::runner {

struct Shard {
  std::uint64_t index = 0;
  std::uint64_t count = 1;
  bool contains(std::uint64_t sample) const { return sample % count == index; }
  std::string str() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// Parses "K/N" with 0 <= K < N; throws std::invalid_argument with the reason.
Shard parse_shard(const std::string& text);

// The samples of `shard` among 0..sample_count-1, ascending.
std::vector<std::uint64_t> shard_samples(const Shard& shard, std::uint64_t sample_count);

}  // namespace quadmc::runner
