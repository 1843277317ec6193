// Box-Muller makes normals in pairs (cos, then the kept sin of the same radius and angle): the
// two halves of a pair must be independent, as must consecutive pairs. A mutation that returned
// the cosine twice passed every other random test (moments and quantiles of single draws).
#include <gtest/gtest.h>

#include <cmath>

#include "quadmc/random/stream.hpp"
#include "support/tolerance.hpp"

namespace quadmc::random {
namespace {

TEST(NormalPairs, HalvesOfAPairAndConsecutivePairsAreUncorrelated) {
  Stream s(2026, 3, Purpose::test);
  constexpr long kPairs = 500'000;
  double within = 0.0, across = 0.0, sq_within = 0.0, prev_second = 0.0;
  double sum = 0.0, sum_sq = 0.0;
  for (long i = 0; i < kPairs; ++i) {
    const double a = s.normal(), b = s.normal();
    within += a * b;
    sq_within += a * a * b * b;
    if (i > 0) across += prev_second * a;
    prev_second = b;
    sum += a + b;
    sum_sq += a * a + b * b;
  }
  const double n = static_cast<double>(kPairs);
  // For independent N(0, 1): E[ab] = 0 with sd 1/sqrt(n) over n pairs; E[a^2 b^2] = 1 (for a
  // repeated value it is E[a^4] = 3), sd sqrt(8/n).
  const double bound = test::tolerance::kStatistical5Sigma;
  EXPECT_NEAR(within / n, 0.0, bound / std::sqrt(n));
  EXPECT_NEAR(across / (n - 1), 0.0, bound / std::sqrt(n - 1));
  EXPECT_NEAR(sq_within / n, 1.0, bound * std::sqrt(8.0 / n));
  EXPECT_NEAR(sum / (2 * n), 0.0, bound / std::sqrt(2 * n));
  EXPECT_NEAR(sum_sq / (2 * n), 1.0, bound * std::sqrt(2.0 / (2 * n)));
}

}  // namespace
}  // namespace quadmc::random
