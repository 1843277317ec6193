// `mpirun -n R quadmc run` end to end (oversubscribed on small machines, as root where the
// container runs as root): the file equals the single-machine file bit for bit (all datasets but
// wall_time_s), with failing flights, with fewer samples than ranks, and after a rank is killed
// (then resumed under MPI and on one machine); rank 0 alone reports.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "quadmc/io/results.hpp"

extern char** environ;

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

// Starts `program args...` with stdout+stderr appended to `log`; returns its pid.
pid_t spawn(const std::string& program, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> full{program};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + program);
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// `mpirun -n ranks quadmc run args...`; --oversubscribe: more ranks than this machine's cores.
pid_t spawn_mpi(int ranks, const std::vector<std::string>& run_args, const fs::path& log) {
  std::vector<std::string> args{"--oversubscribe", "-n", std::to_string(ranks)};
  if (geteuid() == 0) args.push_back("--allow-run-as-root");
  args.push_back(QUADMC_CLI);
  args.push_back("run");
  args.insert(args.end(), run_args.begin(), run_args.end());
  return spawn(QUADMC_MPIEXEC, args, log);
}

int run_mpi(int ranks, const std::vector<std::string>& run_args, const fs::path& log) {
  return wait_for(spawn_mpi(ranks, run_args, log));
}

int run_one(const std::vector<std::string>& run_args, const fs::path& log) {
  std::vector<std::string> args{"run"};
  args.insert(args.end(), run_args.begin(), run_args.end());
  return wait_for(spawn(QUADMC_CLI, args, log));
}

std::string slurp(const fs::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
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

// The pid of rank `rank` among the children of mpirun `parent` (Open MPI puts the rank in each
// process's environment); -1 while it is not started.
pid_t rank_pid(pid_t parent, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  DIR* proc = opendir("/proc");
  if (!proc) return -1;
  pid_t found = -1;
  while (const dirent* e = readdir(proc)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0) continue;
    const fs::path dir = fs::path("/proc") / e->d_name;
    std::ifstream status(dir / "status");
    std::string line;
    pid_t ppid = -1;
    while (std::getline(status, line))
      if (line.rfind("PPid:", 0) == 0) ppid = static_cast<pid_t>(std::atoi(line.c_str() + 5));
    if (ppid != parent) continue;
    const std::string env = slurp(dir / "environ");
    std::size_t p = 0;
    for (std::size_t q; (q = env.find('\0', p)) != std::string::npos; p = q + 1)
      if (env.compare(p, q - p, want) == 0) found = pid;
  }
  closedir(proc);
  return found;
}

// The runs done on rank 0's last progress bar ("[###...] N/M runs") written after `from`.
std::uint64_t runs_shown(const fs::path& log, std::size_t from) {
  const std::string text = slurp(log);
  if (text.size() <= from) return 0;
  const auto bar = text.rfind("] ");
  if (bar == std::string::npos || bar < from) return 0;
  return std::strtoull(text.c_str() + bar + 2, nullptr, 10);
}

// Starts `mpirun -n ranks quadmc run args`, SIGKILLs its last rank once rank 0's progress bar
// shows `runs` runs written, and returns mpirun's exit status.
int run_and_kill_a_rank(int ranks, const std::vector<std::string>& args, std::uint64_t runs,
                        const fs::path& log) {
  std::ofstream(log, std::ios::app)
      << "\n=== " << ranks << " ranks, kill after " << runs << " runs\n";
  const std::size_t log_start = fs::file_size(log);
  const pid_t job = spawn_mpi(ranks, args, log);
  // Wait for written runs rather than a fixed time: MPI start-up varies a lot on a loaded machine.
  for (int i = 0; i < 2000 && runs_shown(log, log_start) < runs; ++i) {
    siginfo_t info{};
    if (waitid(P_PID, static_cast<id_t>(job), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == job)
      break;  // it ended before
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  pid_t victim = -1;
  for (int i = 0; i < 100 && victim < 0; ++i) {
    victim = rank_pid(job, ranks - 1);
    if (victim < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (victim > 0) kill(victim, SIGKILL);
  return wait_for(job);
}

// SIGKILL one worker rank part-way: the job ends (MPI's default), leaving a partial file whose
// samples are a strict subset (the killed rank's block is lost); --resume completes it to the
// single-machine bits, on one machine and under MPI.
TEST(MpiRun, KilledRankLeavesAPartialThatResumesToTheSameBits) {
  const auto d = scratch_dir("kill");
  // kill.json with 10 s flights: at 1 s the 160 runs end in ~0.2 s on an idle machine, before the
  // progress bar shows the runs the kill waits for (seen in CI: the job finished, no partial).
  std::string text = slurp(kData / "kill.json");
  const std::string one_second = "\"duration\": 1.0";
  ASSERT_NE(text.find(one_second), std::string::npos);
  text.replace(text.find(one_second), one_second.size(), "\"duration\": 10.0");
  const auto study = (d / "kill10.json").string();
  std::ofstream(study) << text;
  ASSERT_EQ(run_one({study, "-o", (d / "ref.h5").string(), "--progress", "none"}, d / "log"), 0)
      << slurp(d / "log");
  for (const bool resume_under_mpi : {false, true}) {
    const fs::path out = d / (resume_under_mpi ? "mpi.h5" : "one.h5");
    const fs::path partial = out.string() + ".partial";
    const std::vector<std::string> args{study,           "-o", out.string(), "--threads", "1",
                                        "--flush-every", "1",  "--progress", "bar"};
    const int rc = run_and_kill_a_rank(3, args, 8, d / "log");
    ASSERT_NE(rc, 0) << slurp(d / "log");
    ASSERT_TRUE(fs::exists(partial)) << "mpirun exit " << rc << "\n" << slurp(d / "log");
    ASSERT_FALSE(fs::exists(out));
    const auto done = done_samples(partial);
    EXPECT_GT(done, 0u) << slurp(d / "log");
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
