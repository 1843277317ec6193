// The study runner's results skeleton and files for a morris study: the design's unit points
// are written, and the file is the same bit for bit with 1 or 2 threads, from two merged shards,
// and after an interruption and --resume.
#include "quadmc/runner/study_runner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <sstream>

#include "quadmc/io/results.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "study_runner" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

study::Study morris_study(const char* design = "morris") {
  json sampling = {{"design", design}, {"samples", 3}};
  if (std::string(design) == "morris") sampling["pool"] = 6;
  return study::parse_study(json{{"name", "morris-run"},
                                 {"seed", 5},
                                 {"base", {{"scenario", {{"duration", 3.0}}}}},
                                 {"parameters",
                                  {{{"name", "peak"},
                                    {"pointer", "/wind/gusts/1/peak"},
                                    {"uniform", {{"lower", 2.0}, {"upper", 5.0}}}},
                                   {{"name", "mass"},
                                    {"pointer", "/vehicle/mass"},
                                    {"uniform", {{"lower", 0.9}, {"upper", 1.1}}}}}},
                                 {"sampling", sampling},
                                 {"factors", {{"full_factorial", {"wind"}}}}});
}

TEST(StudyRunner, SkeletonHoldsTheMorrisDesignPointsOnly) {
  const auto s = morris_study();
  const auto r = make_skeleton(s, {});
  ASSERT_EQ(r.design_columns, (std::vector<std::string>{"peak", "mass"}));
  ASSERT_EQ(r.design_points.size(), s.sample_count() * 2);
  for (std::uint64_t k = 0; k < s.sample_count(); ++k) {
    const auto u = study::unit_point(s, k);
    EXPECT_EQ(r.design_points[2 * k], u[0]);
    EXPECT_EQ(r.design_points[2 * k + 1], u[1]);
  }
  const auto plain = make_skeleton(morris_study("sobol"), {});
  EXPECT_TRUE(plain.design_columns.empty());
  EXPECT_TRUE(plain.design_points.empty());
}

RunOptions quiet(const fs::path& out, std::ostream& log) {
  RunOptions o;
  o.output = out;
  o.progress = ProgressMode::none;
  o.log = &log;
  return o;
}

TEST(StudyRunner, MorrisFilesAreIdenticalAcrossThreadsShardsAndResume) {
  const auto s = morris_study();
  const auto d = scratch_dir("morris");
  std::ostringstream log;
  auto o = quiet(d / "t1.h5", log);
  o.threads = 1;
  run_study(s, o);
  o = quiet(d / "t2.h5", log);
  o.threads = 2;
  run_study(s, o);
  const auto one = io::read_results(d / "t1.h5");
  EXPECT_EQ(one.design_points, make_skeleton(s, {}).design_points);
  EXPECT_TRUE(io::differences(one, io::read_results(d / "t2.h5")).empty());
  const fs::path shards[] = {d / "s0.h5", d / "s1.h5"};
  for (std::uint64_t i = 0; i < 2; ++i) {
    o = quiet(shards[i], log);
    o.shard = {i, 2};
    run_study(s, o);
  }
  io::merge_results(shards, d / "merged.h5");
  EXPECT_TRUE(io::differences(one, io::read_results(d / "merged.h5")).empty());
  std::atomic<bool> stop{true};  // interrupted before the first batch: a partial file
  o = quiet(d / "r.h5", log);
  o.interrupt = &stop;
  EXPECT_TRUE(run_study(s, o).interrupted);
  stop = false;
  o.resume = true;
  run_study(s, o);
  EXPECT_TRUE(io::differences(one, io::read_results(d / "r.h5")).empty());
}

}  // namespace
}  // namespace quadmc::runner
