#include "quadmc/random/sobol.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace quadmc::random {
namespace {

// Reference values: scipy.stats.qmc.Sobol(d=32, scramble=False) (scipy 1.10, which uses the same
// new-joe-kuo-6.21201 table), points 1..8 in coordinates 1, 2, 3, 6, 21, 32. Dyadic rationals,
// so the comparison is exact.
TEST(Sobol, FirstPointsMatchPublishedJoeKuoValues) {
  const Sobol s(32);
  const unsigned dims[] = {0, 1, 2, 5, 20, 31};
  const double expected[8][6] = {{0.5, 0.5, 0.5, 0.5, 0.5, 0.5},
                                 {0.75, 0.25, 0.25, 0.75, 0.25, 0.25},
                                 {0.25, 0.75, 0.75, 0.25, 0.75, 0.75},
                                 {0.375, 0.375, 0.625, 0.125, 0.125, 0.125},
                                 {0.875, 0.875, 0.125, 0.625, 0.625, 0.625},
                                 {0.625, 0.125, 0.875, 0.875, 0.375, 0.375},
                                 {0.125, 0.625, 0.375, 0.375, 0.875, 0.875},
                                 {0.1875, 0.3125, 0.9375, 0.3125, 0.1875, 0.8125}};
  for (int i = 0; i < 8; ++i)
    for (int d = 0; d < 6; ++d)
      EXPECT_EQ(s.coordinate(i + 1, dims[d]), expected[i][d])
          << "point " << i + 1 << " dim " << dims[d] + 1;
  EXPECT_EQ(s.coordinate(0, 7), 0.0);
}

// scipy, fast_forward(1000): exercises the recurrence beyond the initial m_i of every degree.
TEST(Sobol, PointOneThousandMatchesScipy) {
  const Sobol s(32);
  EXPECT_EQ(s.coordinate(1000, 0), 0.2197265625);
  EXPECT_EQ(s.coordinate(1000, 1), 0.0966796875);
  EXPECT_EQ(s.coordinate(1000, 9), 0.0693359375);
  EXPECT_EQ(s.coordinate(1000, 20), 0.5224609375);
  EXPECT_EQ(s.coordinate(1000, 31), 0.1455078125);
}

// The defining (0,m)-property of each one-dimensional projection: the first 2^m points
// (origin included) put exactly one point in each interval [k/2^m, (k+1)/2^m).
TEST(Sobol, EachCoordinateIsStratifiedOverPowersOfTwo) {
  const Sobol s(32);
  const unsigned n = 1024;
  for (unsigned d = 0; d < 32; ++d) {
    std::vector<int> hits(n, 0);
    for (unsigned i = 0; i < n; ++i) ++hits[static_cast<unsigned>(s.coordinate(i, d) * n)];
    EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; })) << d;
  }
}

TEST(Sobol, PointFillsAllCoordinatesAndRejectsBadDimensions) {
  const Sobol s(3);
  std::vector<double> p(3);
  s.point(2, p);
  EXPECT_EQ(p, (std::vector<double>{0.75, 0.25, 0.25}));
  EXPECT_THROW(Sobol(0), std::invalid_argument);
  EXPECT_THROW(Sobol(33), std::invalid_argument);
}

}  // namespace
}  // namespace quadmc::random

namespace quadmc::random {
namespace {

// Scrambling keeps the (0,m)-property of every coordinate (one point per 2^-m interval in the
// first 2^m points), moves the points, and is a pure function of the seed.
TEST(Sobol, ScrambledPointsKeepStratificationAndDependOnTheSeed) {
  const Sobol plain(8), a(8, 1), b(8, 1), c(8, 2);
  const unsigned n = 256;
  for (unsigned d = 0; d < 8; ++d) {
    std::vector<int> hits(n, 0);
    bool moved = false, seeded = false;
    for (unsigned i = 0; i < n; ++i) {
      const double x = a.coordinate(i, d);
      ASSERT_GT(x, 0.0);
      ASSERT_LT(x, 1.0);
      ++hits[static_cast<unsigned>(x * n)];
      EXPECT_EQ(x, b.coordinate(i, d));
      moved = moved || x != plain.coordinate(i, d);
      seeded = seeded || x != c.coordinate(i, d);
    }
    EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; })) << d;
    EXPECT_TRUE(moved && seeded) << d;
  }
}

}  // namespace
}  // namespace quadmc::random
