#include "quadmc/study/design.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "quadmc/random/sobol.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

using nlohmann::json;

// Latin hypercube: in every dimension each of the n strata [i/n, (i+1)/n) holds exactly one row.
TEST(Design, LatinHypercubeHitsEachStratumOncePerDimension) {
  for (std::uint64_t n : {1u, 7u, 64u, 1000u}) {
    const Design d(DesignKind::lhs, n, 5, 99);
    ASSERT_EQ(d.rows(), n);
    std::vector<std::set<std::uint64_t>> strata(5);
    std::vector<double> u(5);
    for (std::uint64_t r = 0; r < n; ++r) {
      d.point(r, u);
      for (std::size_t j = 0; j < 5; ++j) {
        ASSERT_GT(u[j], 0.0);
        ASSERT_LT(u[j], 1.0);
        strata[j].insert(static_cast<std::uint64_t>(u[j] * static_cast<double>(n)));
      }
    }
    for (const auto& s : strata) EXPECT_EQ(s.size(), n);
  }
}

TEST(Design, LatinHypercubeDependsOnlyOnSeedAndSize) {
  const Design a(DesignKind::lhs, 20, 3, 1), b(DesignKind::lhs, 20, 3, 1),
      c(DesignKind::lhs, 20, 3, 2);
  std::vector<double> ua(3), ub(3), uc(3);
  bool differs = false;
  for (std::uint64_t r = 0; r < 20; ++r) {
    a.point(r, ua);
    b.point(r, ub);
    c.point(r, uc);
    EXPECT_EQ(ua, ub);
    differs = differs || ua != uc;
  }
  EXPECT_TRUE(differs);
}

TEST(Design, SobolRowsAreSobolPointsSkippingTheOrigin) {
  const Design d(DesignKind::sobol, 16, 4, 0);
  const random::Sobol s(4);
  std::vector<double> u(4);
  d.point(0, u);
  EXPECT_EQ(u, (std::vector<double>{0.5, 0.5, 0.5, 0.5}));
  for (std::uint64_t r = 0; r < 16; ++r) {
    d.point(r, u);
    for (unsigned j = 0; j < 4; ++j) EXPECT_EQ(u[j], s.coordinate(r + 1, j));
  }
}

// Saltelli: N (k + 2) rows; per base sample i the block is A_i, AB^(1)_i .. AB^(k)_i, B_i, where
// AB^(m) equals A except column m-1, which comes from B.
TEST(Design, SaltelliHasTheExpectedRowsAndStructure) {
  const std::uint64_t N = 16;
  const std::size_t k = 5;
  const Design d(DesignKind::saltelli, N, k, 0);
  ASSERT_EQ(d.rows(), N * (k + 2));
  const random::Sobol s(2 * k);
  std::vector<double> a(k), b(k), ab(k);
  for (std::uint64_t i = 0; i < N; ++i) {
    d.point(i * (k + 2), a);
    d.point(i * (k + 2) + k + 1, b);
    for (unsigned j = 0; j < k; ++j) {
      EXPECT_EQ(a[j], s.coordinate(i + 1, j));
      EXPECT_EQ(b[j], s.coordinate(i + 1, static_cast<unsigned>(k + j)));
    }
    for (std::size_t m = 1; m <= k; ++m) {
      d.point(i * (k + 2) + m, ab);
      for (std::size_t j = 0; j < k; ++j) EXPECT_EQ(ab[j], j == m - 1 ? b[j] : a[j]) << i << m << j;
    }
  }
  EXPECT_THROW(d.point(N * (k + 2), a), std::out_of_range);
  EXPECT_THROW(Design(DesignKind::saltelli, 4, 17, 0), std::invalid_argument);
}

// Scrambled Saltelli keeps the structure (AB^(m) = A except column m-1 from B).
TEST(Design, ScrambledSaltelliKeepsTheStructure) {
  const std::size_t k = 3;
  const Design d(DesignKind::saltelli, 8, k, 7, true), plain(DesignKind::saltelli, 8, k, 7);
  std::vector<double> a(k), b(k), ab(k), p(k);
  d.point(0, a);
  d.point(k + 1, b);
  plain.point(0, p);
  EXPECT_NE(a, p);
  for (std::size_t m = 1; m <= k; ++m) {
    d.point(m, ab);
    for (std::size_t j = 0; j < k; ++j) EXPECT_EQ(ab[j], j == m - 1 ? b[j] : a[j]);
  }
}

// Scrambled Sobol rows keep the net property: the first 2^m rows put exactly one point in each
// 2^-m stratum of every dimension, for every m up to the block size. (Dropping scrambled point 0,
// as the unscrambled design drops the origin, leaves one stratum empty and another doubled:
// Owen 2021.) Saltelli's A and B columns are the same scrambled sequence.
TEST(Design, ScrambledSobolRowsFillEveryStratumOnce) {
  const std::size_t k = 6;
  const std::uint64_t n = 512;
  for (std::uint64_t seed : {1u, 7u, 12345u}) {
    const Design sob(DesignKind::sobol, n, k, seed, true);
    const Design sal(DesignKind::saltelli, n, k, seed, true);
    std::vector<double> u(k), a(k), b(k);
    for (std::uint64_t m = 1; m <= n; m *= 2) {
      // hits[d][s]: rows among the first m in stratum s of dimension d (d >= k: Saltelli's B).
      std::vector<std::vector<int>> hits(3 * k, std::vector<int>(m, 0));
      for (std::uint64_t r = 0; r < m; ++r) {
        sob.point(r, u);
        sal.point(r * (k + 2), a);
        sal.point(r * (k + 2) + k + 1, b);
        for (std::size_t j = 0; j < k; ++j) {
          ++hits[j][static_cast<std::size_t>(u[j] * static_cast<double>(m))];
          ++hits[k + j][static_cast<std::size_t>(a[j] * static_cast<double>(m))];
          ++hits[2 * k + j][static_cast<std::size_t>(b[j] * static_cast<double>(m))];
        }
      }
      for (std::size_t d = 0; d < 3 * k; ++d)
        EXPECT_TRUE(std::all_of(hits[d].begin(), hits[d].end(), [](int h) { return h == 1; }))
            << "seed " << seed << ", first " << m << " rows, column " << d;
    }
  }
}

// The unscrambled design still skips the origin (row 0 is Sobol point 1), so existing
// unscrambled studies keep their samples.
TEST(Design, UnscrambledSobolSkipsTheOrigin) {
  const Design d(DesignKind::sobol, 4, 2, 0);
  const random::Sobol s(2);
  std::vector<double> u(2);
  for (std::uint64_t r = 0; r < 4; ++r) {
    d.point(r, u);
    EXPECT_EQ(u[0], s.coordinate(r + 1, 0));
    EXPECT_EQ(u[1], s.coordinate(r + 1, 1));
  }
}

// Through a study: saltelli rows times the grid, quantile transform applied per parameter.
TEST(Design, StudySaltelliCountsAndValues) {
  const Study st = parse_study(
      json{{"name", "sal"},
           {"parameters",
            {{{"pointer", "/wind/gusts/1/peak"}, {"uniform", {{"lower", 2.0}, {"upper", 6.0}}}},
             {{"pointer", "/vehicle/inertia/Izz"}, {"uniform", {{"lower", 0.1}, {"upper", 0.2}}}},
             {{"pointer", "/vehicle/rotor_inertia"}, {"grid", {5e-5, 1e-4}}}}},
           {"sampling", {{"design", "saltelli"}, {"samples", 8}}}});
  EXPECT_EQ(st.design_rows(), 8u * 4);
  EXPECT_EQ(st.sample_count(), 2u * 8 * 4);
  const random::Sobol s(4);
  // Second grid point, base sample 3, row AB^(2): column 1 from B.
  const std::uint64_t k = 1 * 32 + 3 * 4 + 2;
  const auto v = sample_values(st, k);
  EXPECT_EQ(v[0], 2.0 + 4.0 * s.coordinate(4, 0));
  EXPECT_EQ(v[1], 0.1 + (0.2 - 0.1) * s.coordinate(4, 3));
  EXPECT_EQ(v[2], 1e-4);
}

}  // namespace
}  // namespace quadmc::study
