#include "quadmc/random/stream.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace quadmc::random {
namespace {

TEST(Stream, IsAPureFunctionOfSeedSampleAndPurpose) {
  Stream a(42, 7, Purpose::parameters), b(42, 7, Purpose::parameters);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  Stream c(42, 8, Purpose::parameters), d(42, 7, Purpose::turbulence),
      e(43, 7, Purpose::parameters);
  Stream ref(42, 7, Purpose::parameters);
  const auto r = ref.next_u64();
  EXPECT_NE(r, c.next_u64());
  EXPECT_NE(r, d.next_u64());
  EXPECT_NE(r, e.next_u64());
}

// Independent known answer: numpy.random.Philox (Philox4x64-10) with key {seed, sample} and
// counters {purpose, block, 0, 0} gives these words (numpy 1.24, computed when committed).
TEST(Stream, MatchesAnIndependentPhiloxImplementation) {
  Stream s(42, 7, Purpose::parameters);
  const std::uint64_t expected[] = {0xa64064f34e84b9a3u, 0xe287959a866a08fdu, 0x8dc181f009b96c03u,
                                    0xf3f6001d4fa83454u, 0xede72702ca4da55bu, 0xc72c65e676626aecu,
                                    0xd4bcae7cce3d37b7u, 0x2985716a966c3068u};
  for (std::uint64_t w : expected) EXPECT_EQ(s.next_u64(), w);
  EXPECT_EQ(s.words_drawn(), 8u);
}

// uniform_open maps the word range onto (0, 1): the extremes of the formula stay inside.
TEST(Stream, UniformOpenNeverReachesZeroOrOne) {
  Stream s(3, 0, Purpose::test);
  for (int i = 0; i < 100000; ++i) {
    const double u = s.uniform_open();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  // The formula at the smallest and largest 53-bit values, as uniform_open computes them.
  EXPECT_EQ((0.0 + 0.5) * 0x1.0p-53, 0x1.0p-54);
  EXPECT_EQ((static_cast<double>((~std::uint64_t{0}) >> 11) + 0.5) * 0x1.0p-53,
            1.0);  // why the guard
}

TEST(Stream, UniformMomentsMatchTheory) {
  Stream s(1, 0, Purpose::test);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = s.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // 5 standard errors: sd of the mean is sqrt(1/12/n) = 6.5e-4.
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
}

TEST(Stream, NormalMomentsMatchTheory) {
  Stream s(2, 0, Purpose::test);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = s.normal();
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sum4 / n, 3.0, 5 * std::sqrt(96.0 / n));
}

}  // namespace
}  // namespace quadmc::random
