// What the determinism and resume tests take for granted: that "two threads" really
// runs two workers at once (else 1 vs 2 threads compares a run with itself), and that --resume
// skips exactly the samples already on disk and flies only the others (else resume re-flies
// everything and still ends with the right file).
#include <gtest/gtest.h>
#include <tbb/info.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "quadmc/io/results.hpp"
#include "quadmc/runner/batch.hpp"
#include "quadmc/runner/study_runner.hpp"
#include "quadmc/study/study.hpp"
#include "support/process.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;

// --- the batch driver ------------------------------------------------------------------------

TEST(Workers, ThreadCountsResolveToWhatWasAsked) {
  EXPECT_EQ(resolve_threads(1), 1);
  EXPECT_EQ(resolve_threads(2), 2);
  EXPECT_EQ(resolve_threads(5), 5);
  EXPECT_EQ(resolve_threads(0), tbb::info::default_concurrency());
}

// Every sample waits (up to 30 s) until `want` distinct threads are inside the sample function
// at the same time: with fewer workers than asked it times out and the count shows it.
int concurrent_workers(int threads, int want) {
  std::mutex m;
  std::condition_variable cv;
  std::set<std::thread::id> seen;
  int inside = 0, most_inside = 0;
  bool gave_up = false;  // one timeout is enough to know (no 30 s wait per sample)
  SampleFunction fly = [&](std::uint64_t k) -> std::optional<io::SampleRows> {
    std::unique_lock lock(m);
    seen.insert(std::this_thread::get_id());
    most_inside = std::max(most_inside, ++inside);
    cv.notify_all();
    if (!gave_up)
      gave_up = !cv.wait_for(lock, std::chrono::seconds(30), [&] { return most_inside >= want; });
    --inside;
    io::SampleRows rows;
    rows.sample = k;
    rows.runs.resize(1);
    return rows;
  };
  std::vector<std::uint64_t> samples(8);
  for (std::uint64_t k = 0; k < samples.size(); ++k) samples[k] = k;
  BatchOptions o;
  o.threads = threads;
  const auto summary = run_batch(
      samples, fly, [](std::span<const io::SampleRows>) {}, o, nullptr);
  EXPECT_EQ(summary.samples_done, samples.size());
  EXPECT_LE(static_cast<int>(seen.size()), threads) << "more worker threads than asked for";
  return most_inside;
}

TEST(Workers, TwoThreadsRunTwoSamplesAtOnce) {
  EXPECT_EQ(concurrent_workers(2, 2), 2);
}

TEST(Workers, OneThreadRunsOneSampleAtATime) {
  EXPECT_EQ(concurrent_workers(1, 1), 1);
}

// --- the quadmc executable -------------------------------------------------------------------

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "workers" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int run_cli(const std::vector<std::string>& args, const fs::path& log,
            const std::vector<std::string>& env = {}) {
  return test::wait_for(test::spawn(QUADMC_CLI, args, log, env));
}

using test::slurp;

// 40 samples x 2 variants of 5 s flights: long enough (~0.5 s of CPU) to watch and interrupt.
fs::path write_study(const fs::path& dir) {
  const fs::path p = dir / "study.json";
  std::ofstream(p) << R"({"name": "workers-resume", "seed": 77,
    "base": {"scenario": {"duration": 5.0, "maneuver_start": 1.0},
             "wind": {"turbulence": {"enabled": true}}},
    "parameters": [{"pointer": "/wind/direction", "uniform": {"lower": -3.14, "upper": 3.14}}],
    "sampling": {"design": "random", "samples": 40},
    "factors": {"one_at_a_time": ["wind"]}})";
  return p;
}

// `--threads 2` must have two flight tasks flying at once in the process (so a thread count that
// always resolves to 1 shows here even though both files are identical): every task waits until
// two are flying (the meet fault), and the run says when they met. With one worker they never
// would, and the run says so after 60 s.
TEST(Workers, TheCliStartsTheWorkersItIsAskedFor) {
  const auto d = scratch_dir("threads");
  const auto study = write_study(d).string();
  ASSERT_LE(
      run_cli({"run", study, "-o", (d / "t1.h5").string(), "--threads", "1", "--progress", "none"},
              d / "log1"),
      1)
      << slurp(d / "log1");
  ASSERT_LE(
      run_cli({"run", study, "-o", (d / "t2.h5").string(), "--threads", "2", "--progress", "none"},
              d / "log2", {test::fault("meet-at-start:2")}),
      1)
      << slurp(d / "log2");
  EXPECT_NE(slurp(d / "log2").find("fault: 2 tasks met"), std::string::npos) << slurp(d / "log2");
  const auto a = io::read_results(d / "t1.h5"), b = io::read_results(d / "t2.h5");
  EXPECT_TRUE(io::differences(a, b).empty()) << ::testing::PrintToString(io::differences(a, b));
}

std::uint64_t done_samples(const fs::path& partial) {
  try {
    if (!fs::exists(partial)) return 0;
    const auto r = io::read_results(partial);
    std::uint64_t n = 0;
    for (std::uint64_t k = 0; k < r.sample_count; ++k) n += r.sample_done(k);
    return n;
  } catch (const std::exception&) {
    return 0;  // caught mid-creation
  }
}

// Ctrl-C part-way through (raised by the run at its 5th flown sample), then resume through the
// disk as skipped, flies exactly the others, and ends with the uninterrupted run's file.
TEST(Resume, SkipsExactlyTheSamplesOnDiskAndFliesTheRest) {
  const auto d = scratch_dir("resume");
  const fs::path study = write_study(d);
  ASSERT_LE(run_cli({"run", study.string(), "-o", (d / "whole.h5").string(), "--progress", "none"},
                    d / "log"),
            1)
      << slurp(d / "log");
  const fs::path out = d / "r.h5", partial = out.string() + ".partial";
  ASSERT_EQ(run_cli({"run", study.string(), "-o", out.string(), "--threads", "1", "--progress",
                     "none", "--flush-every", "1"},
                    d / "log", {test::fault("sigint-at-sample:5")}),
            130)
      << "the run was not interrupted\n"
      << slurp(d / "log");
  const std::uint64_t done = done_samples(partial);
  ASSERT_GE(done, 5u);
  ASSERT_LT(done, 40u);

  const study::Study s = study::load_study(study);
  RunOptions o;
  o.output = out;
  o.resume = true;
  o.threads = 2;
  o.progress = ProgressMode::none;
  std::ostringstream log;
  o.log = &log;
  const RunReport r = run_study(s, o);
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(r.samples_total, 40u);
  EXPECT_EQ(r.samples_skipped, done) << log.str();
  EXPECT_EQ(r.runs_done, (40 - done) * s.variants.size()) << log.str();
  const auto a = io::read_results(d / "whole.h5"), b = io::read_results(out);
  EXPECT_TRUE(io::differences(a, b).empty()) << ::testing::PrintToString(io::differences(a, b));

  // Resuming a complete file flies nothing.
  const RunReport again = run_study(s, o);
  EXPECT_EQ(again.runs_done, 0u);
}

}  // namespace
}  // namespace quadmc::runner
