// `mpirun -n R quadmc run` end to end (oversubscribed on small machines, as root where the
// container runs as root): the file equals the single-machine file bit for bit (all datasets but
// wall_time_s), with failing flights, with fewer samples than ranks, and after a rank is killed
// (then resumed under MPI and on one machine); rank 0 alone reports.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "quadmc/io/results.hpp"
#include "support/process.hpp"

namespace quadmc::mpi {
namespace {
namespace fs = std::filesystem;

const fs::path kData = fs::path(QUADMC_SOURCE_DIR) / "tests/engine/runner/data";

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "mpi" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using test::slurp;
using test::spawn;
using test::wait_for;

// `mpirun -n ranks quadmc run args...`; --oversubscribe: more ranks than this machine's cores.
pid_t spawn_mpi(int ranks, const std::vector<std::string>& run_args, const fs::path& log,
                const std::vector<std::string>& env = {}) {
  std::vector<std::string> args{"--oversubscribe", "-n", std::to_string(ranks)};
  if (geteuid() == 0) args.push_back("--allow-run-as-root");
  args.push_back(QUADMC_CLI);
  args.push_back("run");
  args.insert(args.end(), run_args.begin(), run_args.end());
  return spawn(QUADMC_MPIEXEC, args, log, env);
}

int run_mpi(int ranks, const std::vector<std::string>& run_args, const fs::path& log,
            const std::vector<std::string>& env = {}) {
  return wait_for(spawn_mpi(ranks, run_args, log, env));
}

int run_one(const std::vector<std::string>& run_args, const fs::path& log,
            const std::vector<std::string>& env = {}) {
  std::vector<std::string> args{"run"};
  args.insert(args.end(), run_args.begin(), run_args.end());
  return wait_for(spawn(QUADMC_CLI, args, log, env));
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// After mpirun has ended on a killed rank, a surviving rank may still be finishing its last
// flush (it handles mpirun's SIGTERM like SIGINT, and a process inside fsync dies only when the
// fsync returns): the partial stays locked for that moment, and any reader is told so. Wait for
// the lock to go (seen in CI on a loaded machine), for at most a minute.
void wait_until_unlocked(const fs::path& partial) {
  for (int i = 0; i < 600; ++i) {
    try {
      (void)io::read_results(partial);
      return;
    } catch (const std::exception& e) {
      if (std::string(e.what()).find("open for writing by another process") == std::string::npos)
        return;  // another problem: the caller's read reports it
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

std::uint64_t done_samples(const fs::path& partial) {
  wait_until_unlocked(partial);
  const auto r = io::read_results(partial);
  std::uint64_t n = 0;
  for (std::uint64_t k = 0; k < r.sample_count; ++k) n += r.sample_done(k);
  return n;
}

// Every dataset but wall_time_s, bit for bit, and every kept trajectory.
void expect_same(const fs::path& a, const fs::path& b) {
  const auto ra = io::read_results(a), rb = io::read_results(b);
  const auto d = io::differences(ra, rb);
  EXPECT_TRUE(d.empty()) << a << " vs " << b << ": " << ::testing::PrintToString(d);
  ASSERT_FALSE(ra.trajectory_samples.empty());
  for (const auto k : ra.trajectory_samples) {
    const auto ta = io::read_trajectories(a, k), tb = io::read_trajectories(b, k);
    ASSERT_EQ(ta.size(), tb.size());
    for (std::size_t v = 0; v < ta.size(); ++v) {
      ASSERT_EQ(ta[v].signals.size(), tb[v].signals.size());
      for (std::size_t s = 0; s < ta[v].signals.size(); ++s) {
        ASSERT_EQ(ta[v].signals[s].data.size(), tb[v].signals[s].data.size());
        EXPECT_EQ(0, std::memcmp(ta[v].signals[s].data.data(), tb[v].signals[s].data.data(),
                                 ta[v].signals[s].data.size() * sizeof(double)))
            << "trajectory " << k << "/" << ta[v].variant << "/" << ta[v].signals[s].name;
      }
    }
  }
}

// The tiny study with `samples` samples (fewer than the ranks when small), keeping the
// trajectories of `kept` samples (0..kept-1).
fs::path tiny_with(const fs::path& dir, int samples, int kept = 1) {
  std::string text = slurp(kData / "tiny.json");
  const std::string key = "\"samples\": 6";
  text.replace(text.find(key), key.size(), "\"samples\": " + std::to_string(samples));
  std::string list;
  for (int k = 0; k < kept; ++k) list += (k ? ", " : "") + std::to_string(k);
  const std::string traj = "\"trajectory_samples\": [1]";
  text.replace(text.find(traj), traj.size(), "\"trajectory_samples\": [" + list + "]");
  const fs::path p =
      dir / ("tiny" + std::to_string(samples) + "-" + std::to_string(kept) + ".json");
  std::ofstream(p) << text;
  return p;
}

TEST(MpiRun, TwoAndThreeRanksWriteTheSingleMachineFile) {
  const auto d = scratch_dir("identity");
  const auto study = (kData / "tiny.json").string();
  ASSERT_EQ(run_one({study, "-o", (d / "one.h5").string(), "--progress", "none"}, d / "one.log"), 0)
      << slurp(d / "one.log");
  ASSERT_EQ(run_mpi(2, {study, "-o", (d / "n2.h5").string(), "--threads", "1"}, d / "n2.log"), 0)
      << slurp(d / "n2.log");
  // Two threads per rank and a flush after every sample: other block sizes, other batches.
  ASSERT_EQ(run_mpi(3,
                    {study, "-o", (d / "n3.h5").string(), "--threads", "2", "--flush-every", "1",
                     "--progress", "lines"},
                    d / "n3.log"),
            0)
      << slurp(d / "n3.log");
  expect_same(d / "one.h5", d / "n2.h5");
  expect_same(d / "one.h5", d / "n3.h5");
  EXPECT_FALSE(fs::exists(d / "n3.h5.partial"));
  // Rank 0 alone prints the summary and the final line.
  const auto log = slurp(d / "n3.log");
  EXPECT_EQ(count(log, "done: 24 of 24 runs"), 1u) << log;
  EXPECT_EQ(count(log, "wrote "), 1u) << log;
}

// Two variants: on 4 or 8 lanes the ranks fly groups of consecutive samples in shared lockstep
// batches (runner::set_grouping); the file equals the scalar path's on one machine.
TEST(MpiRun, SamplesSharingLockstepBatchesGiveTheScalarSingleMachineFile) {
  const auto d = scratch_dir("grouped");
  std::string text = slurp(tiny_with(d, 12));
  const std::string key = "\"full_factorial\": [\"gyro\", \"wind\"]";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "\"full_factorial\": [\"gyro\"]");
  const fs::path study = d / "tiny12-two-variants.json";
  std::ofstream(study) << text;
  ASSERT_EQ(run_one({study.string(), "-o", (d / "one.h5").string(), "--progress", "none", "--simd",
                     "scalar"},
                    d / "log"),
            0)
      << slurp(d / "log");
  ASSERT_EQ(
      run_mpi(
          2, {study.string(), "-o", (d / "n2.h5").string(), "--threads", "2", "--progress", "none"},
          d / "log"),
      0)
      << slurp(d / "log");
  expect_same(d / "one.h5", d / "n2.h5");
}

// Every sample's trajectories kept: the worker ranks write their side files themselves (rank 0
// only checks they are there); the final file holds them all, as on one machine.
TEST(MpiRun, TrajectoriesWrittenByWorkersEqualTheSingleMachineFile) {
  const auto d = scratch_dir("trajectories");
  const auto study = tiny_with(d, 6, 6).string();
  ASSERT_EQ(run_one({study, "-o", (d / "one.h5").string(), "--progress", "none"}, d / "log"), 0)
      << slurp(d / "log");
  ASSERT_EQ(
      run_mpi(3, {study, "-o", (d / "n3.h5").string(), "--threads", "1", "--progress", "none"},
              d / "log"),
      0)
      << slurp(d / "log");
  expect_same(d / "one.h5", d / "n3.h5");
  EXPECT_EQ(io::read_results(d / "n3.h5").trajectory_samples.size(), 6u);
  EXPECT_FALSE(fs::exists(d / "n3.h5.partial.d"));
}

TEST(MpiRun, FewerSamplesThanRanks) {
  const auto d = scratch_dir("few");
  for (const int samples : {1, 2}) {
    const auto study = tiny_with(d, samples).string();
    const auto one = d / ("one" + std::to_string(samples) + ".h5");
    const auto three = d / ("three" + std::to_string(samples) + ".h5");
    ASSERT_EQ(run_one({study, "-o", one.string(), "--progress", "none"}, d / "log"), 0)
        << slurp(d / "log");
    ASSERT_EQ(run_mpi(3, {study, "-o", three.string(), "--threads", "1", "--progress", "none"},
                      d / "log"),
              0)
        << slurp(d / "log");
    expect_same(one, three);
    EXPECT_EQ(io::read_results(three).run_count(), 4u * samples);
  }
}

// Every flight fails early (a 4 Hz controller cannot hold the attitude): the ranks return failed
// rows fast, they are recorded exactly as on one machine, and rank 0's exit status 1 is mpirun's.
TEST(MpiRun, RanksWhoseFlightsAllFail) {
  const auto d = scratch_dir("fail");
  std::ofstream(d / "study.json") << R"({"name": "mpi-all-fail", "seed": 3,
    "base": {"scenario": {"duration": 2.0, "maneuver_start": 0.2}, "controller": {"rate_hz": 4}},
    "parameters": [{"pointer": "/wind/gusts/0/peak", "uniform": {"lower": 0.5, "upper": 3.0}}],
    "sampling": {"samples": 7}, "factors": {"full_factorial": ["gyro", "wind"]},
    "outputs": {"trajectory_samples": [2]}})";
  const auto study = (d / "study.json").string();
  ASSERT_EQ(run_one({study, "-o", (d / "one.h5").string(), "--progress", "none"}, d / "log"), 1)
      << slurp(d / "log");
  ASSERT_EQ(
      run_mpi(3, {study, "-o", (d / "n3.h5").string(), "--threads", "1", "--progress", "none"},
              d / "log"),
      1)
      << slurp(d / "log");
  expect_same(d / "one.h5", d / "n3.h5");
  const auto r = io::read_results(d / "n3.h5");
  for (std::uint64_t k = 0; k < r.run_count(); ++k) EXPECT_NE(r.status[k], 0) << k;
}

// Rank 0 refuses to overwrite before any flight: the workers are released, nobody hangs.
TEST(MpiRun, RefusalOnRankZeroEndsTheJob) {
  const auto d = scratch_dir("refuse");
  const auto study = (kData / "tiny.json").string();
  const auto out = (d / "r.h5").string();
  ASSERT_EQ(run_mpi(2, {study, "-o", out, "--threads", "1", "--progress", "none"}, d / "log"), 0);
  fs::remove(d / "log");
  EXPECT_EQ(run_mpi(3, {study, "-o", out, "--threads", "1", "--progress", "none"}, d / "log"), 2);
  EXPECT_EQ(count(slurp(d / "log"), "--force"), 1u) << slurp(d / "log");
  EXPECT_EQ(run_mpi(2, {study, "-o", out, "--resume", "--progress", "none"}, d / "log"), 0);
  EXPECT_NE(slurp(d / "log").find("already complete"), std::string::npos) << slurp(d / "log");
}

// Ranks that read different studies (MPMD: rank 1 gets another file): rank 0 stops the job with
// a message naming the rank, before any of that rank's rows could be written.
TEST(MpiRun, RanksWithAnotherStudyAreRefused) {
  const auto d = scratch_dir("mismatch");
  const auto other = tiny_with(d, 5).string();
  std::vector<std::string> args{"--oversubscribe"};
  if (geteuid() == 0) args.push_back("--allow-run-as-root");
  const std::string out = (d / "r.h5").string();
  for (const std::string& study : {(kData / "tiny.json").string(), other}) {
    if (study == other) args.push_back(":");
    for (const std::string& a :
         {std::string("-n"), std::string("1"), std::string(QUADMC_CLI), std::string("run"), study,
          std::string("-o"), out, std::string("--threads"), std::string("1"),
          std::string("--progress"), std::string("none")})
      args.push_back(a);
  }
  const int rc = wait_for(spawn(QUADMC_MPIEXEC, args, d / "log"));
  EXPECT_EQ(rc, 2) << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("rank 1 read another study"), std::string::npos)
      << slurp(d / "log");
  EXPECT_FALSE(fs::exists(out));
}

// A rank killed part-way (SIGKILL at its own 2nd flown sample, in the middle of a block it was
// dealt): the job ends (MPI's default), leaving a partial file whose samples are a strict subset
// (the killed rank's block is lost) and that keeps every sample that was on disk before;
// --resume completes it to the single-machine bits, on one machine and under MPI. The partial
// starts with 4 samples committed by a single-machine run killed there, so a kill that comes
// before rank 0 commits anything still leaves something to keep. Rank 0 flies from the start; a
// worker is dealt its first block when it says hello, and the dealing (guided, from 7 samples of
// 36 down) leaves samples for it unless the other two ranks have flown nearly all 36 by then.
TEST(MpiRun, KilledRankLeavesAPartialThatResumesToTheSameBits) {
  const auto d = scratch_dir("kill");
  // kill.json with 10 s flights: each sample is a few milliseconds of work per rank.
  std::string text = slurp(kData / "kill.json");
  const std::string one_second = "\"duration\": 1.0";
  ASSERT_NE(text.find(one_second), std::string::npos);
  text.replace(text.find(one_second), one_second.size(), "\"duration\": 10.0");
  const auto study = (d / "kill10.json").string();
  std::ofstream(study) << text;
  ASSERT_EQ(run_one({study, "-o", (d / "ref.h5").string(), "--progress", "none"}, d / "log"), 0)
      << slurp(d / "log");
  for (const int victim : {0, 2}) {
    SCOPED_TRACE("rank " + std::to_string(victim) + " killed");
    const bool resume_under_mpi = victim == 2;
    const fs::path out = d / ("r" + std::to_string(victim) + ".h5");
    const fs::path partial = out.string() + ".partial";
    const std::vector<std::string> args{study,           "-o", out.string(), "--threads", "1",
                                        "--flush-every", "1",  "--progress", "none"};
    ASSERT_EQ(run_one(args, d / "log", {test::fault("kill-at-commit:4")}), 128 + SIGKILL)
        << slurp(d / "log");
    const auto before = done_samples(partial);
    ASSERT_GE(before, 4u);
    auto resumed = args;
    resumed.push_back("--resume");
    const int rc = run_mpi(3, resumed, d / "log",
                           {test::fault("kill-at-sample:2,rank=" + std::to_string(victim))});
    ASSERT_NE(rc, 0) << slurp(d / "log");
    ASSERT_TRUE(fs::exists(partial)) << "mpirun exit " << rc << "\n" << slurp(d / "log");
    ASSERT_FALSE(fs::exists(out));
    const auto done = done_samples(partial);
    EXPECT_GE(done, before) << "the killed job lost samples that were on disk";
    EXPECT_LT(done, 40u) << slurp(d / "log");
    std::vector<std::string> resume{study, "-o", out.string(), "--resume", "--progress", "none"};
    if (resume_under_mpi) {
      ASSERT_EQ(run_mpi(2, resume, d / "log"), 0) << slurp(d / "log");
    } else {
      ASSERT_EQ(run_one(resume, d / "log"), 0) << slurp(d / "log");
    }
    EXPECT_FALSE(fs::exists(partial));
    expect_same(d / "ref.h5", out);
  }
}

}  // namespace
}  // namespace quadmc::mpi
