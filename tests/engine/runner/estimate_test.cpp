// The estimate `quadmc validate`, `quadmc run` and the Python module share: memory and disk from
// the study's counts, the resource verdict, and the human-readable units.
#include "quadmc/runner/estimate.hpp"

#include <gtest/gtest.h>

#include "quadmc/study/study.hpp"

namespace quadmc::runner {
namespace {

study::Study smoke() {
  return study::load_study(std::string(QUADMC_SOURCE_DIR) + "/studies/smoke.json");
}

TEST(Estimate, ResourcesGrowWithThreadsAndKeptTrajectories) {
  const auto s = smoke();
  const auto one = estimate_resources(s, 1), two = estimate_resources(s, 2);
  EXPECT_EQ(one.threads, 1u);
  EXPECT_GT(two.memory_bytes, one.memory_bytes);
  EXPECT_EQ(two.disk_bytes, one.disk_bytes);  // the file does not depend on the threads
  EXPECT_GT(one.trajectory_bytes, 0);         // smoke.json keeps sample 0's trajectories
  auto none = s;
  none.outputs.trajectory_samples.clear();
  EXPECT_EQ(estimate_resources(none, 1).trajectory_bytes, 0);
  EXPECT_LT(estimate_resources(none, 1).disk_bytes, one.disk_bytes);
}

TEST(Estimate, VerdictRefusesMoreThanTheMachineHasUnlessAllowed) {
  const auto s = smoke();
  Estimate e = estimate_resources(s, 1);
  e.memory_available = e.memory_bytes / 2;
  const auto refused = judge(s, e, false, false);
  ASSERT_EQ(refused.errors.size(), 1u);
  EXPECT_NE(refused.errors[0].find("--allow-large"), std::string::npos);
  const auto allowed = judge(s, e, true, false);
  EXPECT_TRUE(allowed.errors.empty());
  ASSERT_EQ(allowed.warnings.size(), 1u);
  e.memory_available = e.memory_bytes * 2;
  e.per_run_s = s.outputs.run_time_limit_s * 2;
  EXPECT_TRUE(judge(s, e, false, false).warnings.empty());  // untimed: no time-out warning
  EXPECT_EQ(judge(s, e, false, true).warnings.size(), 1u);
}

TEST(Estimate, HumanUnits) {
  EXPECT_EQ(human_seconds(1.5), "1.5 s");
  EXPECT_EQ(human_seconds(300), "5 min");
  EXPECT_EQ(human_bytes(2.5e6), "2.5 MB");
  EXPECT_EQ(human_bytes(999), "999 B");
}

}  // namespace
}  // namespace quadmc::runner
