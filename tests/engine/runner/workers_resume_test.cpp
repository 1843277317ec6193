// What the determinism and resume tests take for granted (issue 16): that "two threads" really
// runs two workers at once (else 1 vs 2 threads compares a run with itself), and that --resume
// skips exactly the samples already on disk and flies only the others (else resume re-flies
// everything and still ends with the right file).
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <tbb/info.h>
#include <unistd.h>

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

extern char** environ;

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

pid_t spawn_cli(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> full{QUADMC_CLI};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, QUADMC_CLI, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + std::string(QUADMC_CLI));
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string slurp(const fs::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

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

int thread_count(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (!d) return 0;
  int n = 0;
  while (const dirent* e = readdir(d))
    if (e->d_name[0] != '.') ++n;
  closedir(d);
  return n;
}

// The most threads the process had while it ran (polled every millisecond).
int peak_threads(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = spawn_cli(args, log);
  int peak = 0;
  while (waitpid(pid, nullptr, WNOHANG) == 0) {
    peak = std::max(peak, thread_count(pid));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return peak;
}

// `--threads 2` must give the process one more worker thread than `--threads 1` (the driver's
// own threads are the same in both), so a thread count that always resolves to 1 shows here even
// though both files are identical.
TEST(Workers, TheCliStartsTheWorkersItIsAskedFor) {
  const auto d = scratch_dir("threads");
  const auto study = write_study(d).string();
  const int one = peak_threads(
      {"run", study, "-o", (d / "t1.h5").string(), "--threads", "1", "--progress", "none"},
      d / "log");
  const int two = peak_threads(
      {"run", study, "-o", (d / "t2.h5").string(), "--threads", "2", "--progress", "none"},
      d / "log");
  ASSERT_TRUE(fs::exists(d / "t1.h5") && fs::exists(d / "t2.h5")) << slurp(d / "log");
  EXPECT_GE(two, one + 1) << "threads seen: " << one << " with --threads 1, " << two
                          << " with --threads 2";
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

// Ctrl-C part-way through, then resume through the library: it reports exactly the samples on
// disk as skipped, flies exactly the others, and ends with the uninterrupted run's file.
TEST(Resume, SkipsExactlyTheSamplesOnDiskAndFliesTheRest) {
  const auto d = scratch_dir("resume");
  const fs::path study = write_study(d);
  ASSERT_LE(wait_exit(spawn_cli(
                {"run", study.string(), "-o", (d / "whole.h5").string(), "--progress", "none"},
                d / "log")),
            1)
      << slurp(d / "log");
  const fs::path out = d / "r.h5", partial = out.string() + ".partial";
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);  // read the partial while the child writes it
  const pid_t pid = spawn_cli({"run", study.string(), "-o", out.string(), "--threads", "1",
                               "--progress", "none", "--flush-every", "1"},
                              d / "log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (done_samples(partial) < 5 && std::chrono::steady_clock::now() < deadline &&
         waitpid(pid, nullptr, WNOHANG) == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGINT);
  ASSERT_EQ(wait_exit(pid), 130) << "the run finished before it was interrupted\n"
                                 << slurp(d / "log");
  const std::uint64_t done = done_samples(partial);
  ASSERT_GT(done, 0u);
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
