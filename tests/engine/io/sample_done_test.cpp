// A sample is done only when every one of its runs is: resume re-flies a sample any of whose
// variants is missing (a mutant that looked at the first variant only passed every other test).
#include <gtest/gtest.h>

#include "quadmc/io/results.hpp"

namespace quadmc::io {
namespace {

TEST(SampleDone, OnlyWhenEveryVariantOfTheSampleIsDone) {
  Results r;
  r.sample_count = 3;
  r.variants = {{"simplified", {}}, {"gyro", {true}}, {"wind", {false, false, false, true}}};
  allocate_rows(r);
  ASSERT_EQ(r.done.size(), 9u);
  for (std::uint64_t k = 0; k < 3; ++k) EXPECT_FALSE(r.sample_done(k));
  // Sample 0: all three; sample 1: all but the last; sample 2: all but the first.
  for (std::size_t v = 0; v < 3; ++v) r.done[0 * 3 + v] = 1;
  r.done[1 * 3 + 0] = r.done[1 * 3 + 1] = 1;
  r.done[2 * 3 + 1] = r.done[2 * 3 + 2] = 1;
  EXPECT_TRUE(r.sample_done(0));
  EXPECT_FALSE(r.sample_done(1));
  EXPECT_FALSE(r.sample_done(2));
}

}  // namespace
}  // namespace quadmc::io
