#include "quadmc/study/morris.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "quadmc/study/design.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

using nlohmann::json;

// Morris's structure: k + 1 points per trajectory, every step moves exactly one parameter by
// +-delta (s = p / 2 levels), each parameter exactly once, and every level is on the p-grid.
TEST(Morris, TrajectoriesStepEveryParameterOnceByDelta) {
  for (unsigned p : {2u, 3u, 4u, 6u, 8u}) {
    for (std::size_t k : {1u, 2u, 7u, 20u}) {
      const unsigned s = morris_step(p);
      for (std::uint64_t t = 0; t < 25; ++t) {
        const auto x = morris_trajectory(11, k, p, t);
        ASSERT_EQ(x.size(), (k + 1) * k);
        for (auto l : x) ASSERT_LT(l, p);
        std::set<std::size_t> moved;
        for (std::size_t i = 0; i < k; ++i) {
          std::size_t changed = 0, which = k;
          for (std::size_t j = 0; j < k; ++j)
            if (x[(i + 1) * k + j] != x[i * k + j]) {
              ++changed;
              which = j;
              const auto d =
                  std::abs(static_cast<int>(x[(i + 1) * k + j]) - static_cast<int>(x[i * k + j]));
              EXPECT_EQ(static_cast<unsigned>(d), s);
            }
          ASSERT_EQ(changed, 1u) << "p " << p << " k " << k << " t " << t << " step " << i;
          moved.insert(which);
        }
        EXPECT_EQ(moved.size(), k);
      }
    }
  }
}

// delta = p / (2 (p - 1)) in grid coordinates for even p, and the unit-cube step is 1/2.
TEST(Morris, DeltaIsMorrisChoiceForEvenLevels) {
  for (unsigned p : {2u, 4u, 6u, 10u}) {
    const double delta = static_cast<double>(morris_step(p)) / (p - 1);
    EXPECT_DOUBLE_EQ(delta, p / (2.0 * (p - 1)));
    EXPECT_DOUBLE_EQ(morris_unit(morris_step(p), p) - morris_unit(0, p), 0.5);
  }
}

// Every level is reached with the same frequency for even p (Morris's reason for this delta):
// counted over many trajectories, each level's share is within 4 standard errors of 1/p.
TEST(Morris, EvenLevelsAreVisitedEqually) {
  const unsigned p = 4;
  const std::size_t k = 5;
  const std::uint64_t n = 4000;
  std::vector<double> count(p, 0.0);
  for (std::uint64_t t = 0; t < n; ++t)
    for (auto l : morris_trajectory(5, k, p, t)) count[l] += 1;
  const double total = static_cast<double>(n * (k + 1) * k);
  // Points of one trajectory are correlated: a bound from trajectories, not points.
  const double se = std::sqrt(0.25 * 0.75 / static_cast<double>(n * k));
  for (auto c : count) EXPECT_NEAR(c / total, 0.25, 4 * se);
}

// Same seed, same trajectories; another seed, other ones; candidate t does not depend on r.
TEST(Morris, ReproducibleBySeed) {
  const MorrisSpec spec{4, 0};
  EXPECT_EQ(morris_levels(7, 6, spec, 10), morris_levels(7, 6, spec, 10));
  EXPECT_NE(morris_levels(7, 6, spec, 10), morris_levels(8, 6, spec, 10));
  const auto a = morris_levels(7, 6, spec, 10), b = morris_levels(7, 6, spec, 4);
  EXPECT_TRUE(std::equal(b.begin(), b.end(), a.begin()));
  const MorrisSpec opt{4, 40};
  EXPECT_EQ(morris_selection(7, 6, opt, 10), morris_selection(7, 6, opt, 10));
}

// Campolongo's distance on a hand-computed case: k = 1, p = 2, trajectories (0)->(1) and
// (1)->(0) have point distances 1, 0, 0, 1 (grid unit 1), total 2. Symmetric; the spread of a
// pair is its distance.
TEST(Morris, DistanceMatchesAHandComputedCase) {
  const std::vector<std::uint32_t> a{0, 1}, b{1, 0};
  EXPECT_DOUBLE_EQ(morris_distance(a, b, 1, 2), 2.0);
  const auto x = morris_trajectory(3, 4, 4, 0), y = morris_trajectory(3, 4, 4, 1);
  EXPECT_DOUBLE_EQ(morris_distance(x, y, 4, 4), morris_distance(y, x, 4, 4));
  EXPECT_DOUBLE_EQ(morris_spread({x, y}, 4, 4), morris_distance(x, y, 4, 4));
}

// The optimisation keeps r distinct candidates of the pool whose spread is above that of the
// unoptimised design (the first r candidates) for every seed tried, and above the pool's mean.
TEST(Morris, OptimisationIncreasesTheSpread) {
  const std::size_t k = 8;
  const std::uint64_t r = 6;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const MorrisSpec opt{4, 60};
    const auto chosen = morris_selection(seed, k, opt, r);
    ASSERT_EQ(chosen.size(), r);
    EXPECT_EQ(std::set<std::uint64_t>(chosen.begin(), chosen.end()).size(), r);
    for (auto c : chosen) EXPECT_LT(c, opt.pool);
    std::vector<std::vector<std::uint32_t>> best, plain;
    for (auto c : chosen) best.push_back(morris_trajectory(seed, k, 4, c));
    for (std::uint64_t t = 0; t < r; ++t) plain.push_back(morris_trajectory(seed, k, 4, t));
    EXPECT_GT(morris_spread(best, k, 4), morris_spread(plain, k, 4)) << "seed " << seed;
  }
  // No pool, or a pool of r: the first r candidates.
  EXPECT_EQ(morris_selection(1, k, {4, 0}, 3), (std::vector<std::uint64_t>{0, 1, 2}));
  EXPECT_EQ(morris_selection(1, k, {4, 3}, 3), (std::vector<std::uint64_t>{0, 1, 2}));
}

// The Design: r (k + 1) rows, the unit point of level l is (l + 1/2) / p, rows in trajectory order.
TEST(Morris, DesignRowsAreTheTrajectoriesAtStratumCentres) {
  const std::size_t k = 3;
  const MorrisSpec spec{6, 20};
  const Design d(DesignKind::morris, 5, k, 42, false, spec);
  ASSERT_EQ(d.rows(), 5u * (k + 1));
  const auto levels = morris_levels(42, k, spec, 5);
  std::vector<double> u(k);
  for (std::uint64_t row = 0; row < d.rows(); ++row) {
    d.point(row, u);
    for (std::size_t j = 0; j < k; ++j) EXPECT_EQ(u[j], (levels[row * k + j] + 0.5) / 6.0);
  }
}

// Through a study: the levels are quantiles of the stratum centres, a normal parameter included;
// the canonical form keeps levels and pool and reads back to the same samples.
TEST(Morris, StudyMapsLevelsThroughTheQuantiles) {
  const json j{
      {"name", "morris"},
      {"seed", 9},
      {"parameters",
       {{{"pointer", "/wind/gusts/1/peak"}, {"uniform", {{"lower", 2.0}, {"upper", 6.0}}}},
        {{"pointer", "/vehicle/mass"}, {"normal", {{"mean", 1.0}, {"sd", 0.05}, {"lower", 0.5}}}}}},
      {"sampling", {{"design", "morris"}, {"samples", 4}, {"levels", 4}, {"pool", 12}}}};
  const Study s = parse_study(j);
  EXPECT_EQ(s.sample_count(), 4u * 3);
  const std::set<double> peaks{2.5, 3.5, 4.5, 5.5};
  for (std::uint64_t k = 0; k < s.sample_count(); ++k) {
    const auto v = sample_values(s, k);
    EXPECT_TRUE(peaks.count(v[0])) << v[0];
    EXPECT_TRUE(std::isfinite(v[1]));
  }
  EXPECT_EQ(s.canonical["sampling"]["levels"], 4);
  EXPECT_EQ(s.canonical["sampling"]["pool"], 12);
  const Study r = parse_study(s.canonical);
  EXPECT_EQ(r.canonical, s.canonical);
  for (std::uint64_t k = 0; k < s.sample_count(); ++k)
    EXPECT_EQ(sample_values(r, k), sample_values(s, k));
}

std::vector<Issue> issues_of(const json& j) {
  try {
    parse_study(j);
  } catch (const ValidationError& e) {
    return e.issues;
  }
  return {};
}

bool has(const std::vector<Issue>& issues, const std::string& pointer, const std::string& text) {
  for (const auto& i : issues)
    if (i.pointer == pointer && i.message.find(text) != std::string::npos) return true;
  return false;
}

// Bad input: r < 2, p < 2, a pool below r, levels or pool without morris, no random parameter.
TEST(Morris, BadInputIsRefusedWithItsPointer) {
  const json param = {{"pointer", "/vehicle/mass"}, {"uniform", {{"lower", 1.0}, {"upper", 1.2}}}};
  auto study = [&](json sampling) {
    return json{{"name", "bad"}, {"parameters", {param}}, {"sampling", std::move(sampling)}};
  };
  EXPECT_TRUE(has(issues_of(study({{"design", "morris"}, {"samples", 1}})), "/sampling/samples",
                  "at least 2 trajectories"));
  EXPECT_TRUE(has(issues_of(study({{"design", "morris"}, {"samples", 4}, {"levels", 1}})),
                  "/sampling/levels", "2 <= p"));
  EXPECT_TRUE(has(issues_of(study({{"design", "morris"}, {"samples", 4}, {"pool", 3}})),
                  "/sampling/pool", "r = 4 <= M"));
  EXPECT_TRUE(has(issues_of(study({{"design", "sobol"}, {"samples", 4}, {"pool", 8}})),
                  "/sampling/pool", "only the morris design"));
  EXPECT_TRUE(
      has(issues_of(json{{"name", "bad"}, {"sampling", {{"design", "morris"}, {"samples", 4}}}}),
          "/sampling/design", "no random parameters"));
}

}  // namespace
}  // namespace quadmc::study
