// runner::rerun (rerun.cpp) on a file written by run_study: what it compares, bit for bit or
// within the cross-numerics tolerance, and what it refuses. The `quadmc rerun` command line
// (exit codes, CSV output) is in cli_test.cpp.
#include "quadmc/runner/rerun.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>

#include "quadmc/config/numerics.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/runner/study_runner.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "rerun";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove_all(p);
  return p;
}

// studies/smoke.json (2 samples x 4 variants), flown once per test process. CTest runs each test
// in a process of its own, several at once: each flies into a file named after its test, never
// into another test's (a shared file would be locked by whichever test is writing it).
const fs::path& smoke_file() {
  static const fs::path out = [] {
    std::string name = "smoke-";
    name += ::testing::UnitTest::GetInstance()->current_test_info()->name();
    name += ".h5";
    const fs::path p = scratch(name);
    RunOptions o;
    o.output = p;
    o.threads = 1;
    o.progress = ProgressMode::none;
    std::ostringstream log;
    o.log = &log;
    (void)run_study(study::load_study(fs::path(QUADMC_SOURCE_DIR) / "studies" / "smoke.json"), o);
    return p;
  }();
  return out;
}

RerunOptions to(const std::string& name, std::uint64_t sample) {
  RerunOptions o;
  o.sample = sample;
  o.output = scratch(name);
  o.decimation = 50;
  return o;
}

TEST(Rerun, EveryVariantOfTheSampleIsComparedBitForBit) {
  const RerunOptions o = to("all.h5", 1);
  const RerunReport r = rerun(smoke_file(), o);
  EXPECT_TRUE(r.bit_exact);
  EXPECT_EQ(r.stored_numerics, kNumericsVersion);
  const io::Results stored = io::read_results(smoke_file());
  std::vector<std::string> names;
  for (const auto& v : stored.variants) names.push_back(v.name);
  EXPECT_EQ(r.compared, names);
  EXPECT_TRUE(r.mismatches.empty()) << ::testing::PrintToString(r.mismatches);
  // The output holds the sample's rows, equal to the stored ones, and its trajectories.
  const io::Results out = io::read_results(o.output);
  EXPECT_EQ(out.trajectory_samples, std::vector<std::uint64_t>{1});
  EXPECT_TRUE(out.sample_done(1));
  EXPECT_FALSE(out.sample_done(0));
  const std::uint64_t V = names.size();
  for (std::size_t m = 0; m < stored.metrics.size(); ++m)
    for (std::uint64_t v = 0; v < V; ++v) {
      const double a = stored.metrics[m][V + v], b = out.metrics[m][V + v];
      EXPECT_TRUE(a == b || (std::isnan(a) && std::isnan(b))) << stored.metric_specs[m].name;
    }
  EXPECT_EQ(io::read_trajectories(o.output, 1).size(), V);
}

TEST(Rerun, OneVariantIsTheOnlyOneCompared) {
  RerunOptions o = to("one.h5", 0);
  o.variant = "gyro";
  const RerunReport r = rerun(smoke_file(), o);
  EXPECT_EQ(r.compared, std::vector<std::string>{"gyro"});
  EXPECT_TRUE(r.mismatches.empty()) << ::testing::PrintToString(r.mismatches);
}

TEST(Rerun, ASampleOutsideTheStudyIsRefusedByName) {
  try {
    (void)rerun(smoke_file(), to("outside.h5", 2));
    FAIL() << "sample 2 of 2 must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "sample 2 is not in the study (it has 2 samples)");
  }
}

// A copy of the smoke file written by `numerics` with one metric of sample 0, variant 0 set to
// `value(flown)` (its checksum recomputed, so that only the number differs).
struct Edited {
  fs::path path;
  std::string metric;
  double flown;
};
Edited edited(const std::string& name, std::int64_t numerics,
              const std::function<double(double)>& value) {
  io::Results r = io::read_results(smoke_file());
  // The metric of largest magnitude: the tolerance's relative part dominates its absolute one.
  std::size_t best = 0;
  for (std::size_t m = 0; m < r.metrics.size(); ++m)
    if (std::isfinite(r.metrics[m][0]) &&
        std::fabs(r.metrics[m][0]) > std::fabs(r.metrics[best][0]))
      best = m;
  Edited e{scratch(name), r.metric_specs[best].name, r.metrics[best][0]};
  r.metrics[best][0] = value(e.flown);
  r.checksum[0] = io::sample_checksum(r, 0);
  r.numerics_version = numerics;
  io::write_results(e.path, r);
  return e;
}

TEST(Rerun, AnotherNumericsVersionIsComparedWithinTheToleranceOfTheLargerMagnitude) {
  // T = relative * |flown| + absolute: a change of T (1 + relative / 2) is beyond T but within
  // the tolerance relative * max(|stored|, |flown|) + absolute, whose stored value is larger.
  const auto T = [](double f) {
    return kCrossNumericsRelative * std::fabs(f) + kCrossNumericsAbsolute;
  };
  const auto near = edited("near.h5", kNumericsVersion - 1,
                           [&](double f) { return f + T(f) * (1 + kCrossNumericsRelative / 2); });
  ASSERT_GT(std::fabs(near.flown), 1.0) << near.metric;
  RerunOptions o = to("near_out.h5", 0);
  const RerunReport r = rerun(near.path, o);
  EXPECT_FALSE(r.bit_exact);
  EXPECT_EQ(r.stored_numerics, kNumericsVersion - 1);
  EXPECT_TRUE(r.mismatches.empty()) << ::testing::PrintToString(r.mismatches);
  // Twice the tolerance is a mismatch, named.
  const auto far = edited("far.h5", kNumericsVersion - 1, [&](double f) { return f + 2 * T(f); });
  const RerunReport q = rerun(far.path, to("far_out.h5", 0));
  ASSERT_EQ(q.mismatches.size(), 1u) << ::testing::PrintToString(q.mismatches);
  EXPECT_EQ(q.mismatches[0].rfind("simplified " + far.metric + ": stored ", 0), 0u)
      << q.mismatches[0];
  // The same change of a file of this numerics version is compared bit for bit.
  const auto same = edited("same.h5", kNumericsVersion, [&](double f) { return f + T(f) / 2; });
  EXPECT_EQ(rerun(same.path, to("same_out.h5", 0)).mismatches.size(), 1u);
}

}  // namespace
}  // namespace quadmc::runner
