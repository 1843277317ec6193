#include "quadmc/runner/shard.hpp"

#include <gtest/gtest.h>

#include <set>

namespace quadmc::runner {
namespace {

TEST(Shard, ParsesAndRejects) {
  const Shard s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 5u);
  EXPECT_EQ(s.str(), "2/5");
  for (const char* bad : {"", "3", "5/5", "1/0", "a/2", "1/2x", "-1/2"})
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
}

TEST(Shard, ShardsPartitionTheSamples) {
  const std::uint64_t n = 23;
  std::multiset<std::uint64_t> all;
  for (std::uint64_t k = 0; k < 4; ++k)
    for (auto s : shard_samples({k, 4}, n)) {
      EXPECT_EQ(s % 4, k);
      all.insert(s);
    }
  ASSERT_EQ(all.size(), n);
  for (std::uint64_t s = 0; s < n; ++s) EXPECT_EQ(all.count(s), 1u);
}

}  // namespace
}  // namespace quadmc::runner
