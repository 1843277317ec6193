// Edges the moment and known-answer tests miss (each found by a surviving mutant,
// docs/testing.md): a choice's interval is [cumulative weight before it, cumulative weight after)
// so a boundary draw goes to the next choice and a zero-weight choice is never drawn; and the
// scrambled Sobol sequence's random digital shift makes every point uniform over the seeds (the
// linear scramble alone leaves point 1 in [0.5, 1) whatever the seed).
#include <gtest/gtest.h>

#include <cmath>

#include "quadmc/random/distributions.hpp"
#include "quadmc/random/sobol.hpp"
#include "support/tolerance.hpp"

namespace quadmc::random {
namespace {

TEST(Boundaries, ChoiceIntervalsAreClosedBelowOpenAbove) {
  // u = 0.5 is exactly the unscrambled Sobol sequence's first point.
  EXPECT_EQ((Choice{{1.0, 1.0}}.index(0.5)), 1u);
  EXPECT_EQ((Choice{{1.0, 1.0, 2.0}}.index(0.5)), 2u);
  EXPECT_EQ((Choice{{1.0, 1.0}}.index(0.0)), 0u);
  // A zero weight is never drawn, not even at u = 0.
  EXPECT_EQ((Choice{{0.0, 1.0}}.index(0.0)), 1u);
  EXPECT_EQ((Choice{{1.0, 0.0, 1.0}}.index(0.5)), 2u);
}

TEST(Boundaries, ScrambledSobolPointsAreUniformOverSeeds) {
  // Coordinate j of points 0, 1 and 2 over 4000 scramble seeds: mean 1/2, sd sqrt(1/12/4000).
  constexpr int kSeeds = 4000;
  for (std::uint64_t i : {0u, 1u, 2u}) {
    for (unsigned j : {0u, 1u, 4u}) {
      double sum = 0.0;
      for (int s = 0; s < kSeeds; ++s) sum += Sobol(5, 1000 + s).coordinate(i, j);
      EXPECT_NEAR(sum / kSeeds, 0.5,
                  test::tolerance::kStatistical5Sigma * std::sqrt(1.0 / 12.0 / kSeeds))
          << "point " << i << ", dimension " << j;
    }
  }
}

}  // namespace
}  // namespace quadmc::random
