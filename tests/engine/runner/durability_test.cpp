// The results file's fault-injection suite: a full disk at every write, SIGKILL at
// every rename/removal/flush point, flipped bytes in partial files, two writers on one output,
// and the smaller ways of losing or misreporting results. Each asserts that nothing completed is
// lost and that no wrong file is ever presented as complete: whenever `quadmc run` exits 0/1 the
// file equals, bit for bit, an undisturbed run's.
//
// QUADMC_TEST_CLI=<path> runs these against another quadmc binary (e.g. an older build, to see
// the bugs they reproduce).
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quadmc/config/numerics.hpp"
#include "quadmc/io/h5.hpp"
#include "quadmc/io/results.hpp"
#include "support/process.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;

const fs::path kData = fs::path(QUADMC_SOURCE_DIR) / "tests/engine/runner/data";

const char* cli() {
  const char* c = std::getenv("QUADMC_TEST_CLI");
  return c && *c ? c : QUADMC_CLI;
}

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "durability" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using test::slurp;
using test::wait_for;

// Starts `quadmc args...` (extra environment `env`, "NAME=VALUE") with stdout+stderr to `log`.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log,
            const std::vector<std::string>& env = {}, const fs::path& cwd = {}) {
  return test::spawn(cli(), args, log, env, cwd);
}

int run(const std::vector<std::string>& args, const fs::path& log,
        const std::vector<std::string>& env = {}, const fs::path& cwd = {}) {
  return wait_for(spawn(args, log, env, cwd));
}

bool contains(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

// Empty when `a` and `b` hold the same results (every deterministic dataset bit for bit, and
// every kept trajectory); else what differs, or why they cannot be read.
std::string compare(const fs::path& a, const fs::path& b) {
  try {
    const auto ra = io::read_results(a), rb = io::read_results(b);
    const auto d = io::differences(ra, rb);
    if (!d.empty()) return ::testing::PrintToString(d);
    if (!rb.complete) return b.string() + " is not marked complete";
    for (const auto k : ra.trajectory_samples) {
      const auto ta = io::read_trajectories(a, k), tb = io::read_trajectories(b, k);
      if (ta.size() != tb.size()) return "trajectory count of sample " + std::to_string(k);
      for (std::size_t v = 0; v < ta.size(); ++v)
        for (std::size_t s = 0; s < ta[v].signals.size(); ++s)
          if (ta[v].signals[s].data.size() != tb[v].signals[s].data.size() ||
              std::memcmp(ta[v].signals[s].data.data(), tb[v].signals[s].data.data(),
                          ta[v].signals[s].data.size() * sizeof(double)) != 0)
            return "trajectory " + std::to_string(k) + "/" + ta[v].variant;
    }
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

// A study writing several kept-trajectory side files: 6 samples x 4 variants, 2 s flights.
fs::path side_file_study(const fs::path& dir) {
  std::string text = slurp(kData / "tiny.json");
  const std::string from = R"("trajectory_samples": [1])",
                    to = R"("trajectory_samples": [0, 2, 4])";
  text.replace(text.find(from), from.size(), to);
  const fs::path p = dir / "study.json";
  std::ofstream(p) << text;
  return p;
}

std::vector<std::string> run_args(const fs::path& study, const fs::path& out) {
  return {"run", study.string(), "-o",   out.string(),    "--threads",
          "1",   "--progress",   "none", "--flush-every", "1"};
}

// A tmpfs of 3 MiB mounted at `dir` for the lifetime of this object (skipped when impossible).
struct SmallDisk {
  fs::path dir;
  bool mounted = false;
  explicit SmallDisk(fs::path d) : dir(std::move(d)) {
    fs::create_directories(dir);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=3m") == 0;
  }
  ~SmallDisk() {
    if (mounted) ::umount2(dir.c_str(), MNT_DETACH);
  }
  // Fills the disk up to `free_bytes` left (a ballast file).
  void leave_free(std::uintmax_t free_bytes) {
    fs::remove(dir / "ballast");
    const auto avail = fs::space(dir).available;
    if (avail <= free_bytes) return;
    std::ofstream os(dir / "ballast", std::ios::binary);
    std::vector<char> block(4096, 'x');
    for (std::uintmax_t n = 0; n + free_bytes < avail; n += block.size())
      os.write(block.data(), static_cast<std::streamsize>(block.size()));
  }
  void free_space() { fs::remove(dir / "ballast"); }
};

// ---- 1. disk full at every write ---------------------------------------------------------------

TEST(Durability, DiskFullAtEveryWriteLosesNothingAndResumesToTheSameBits) {
  const auto d = scratch_dir("enospc");
  const auto study = side_file_study(d);
  ASSERT_EQ(run(run_args(study, d / "whole.h5"), d / "log"), 0) << slurp(d / "log");
  SmallDisk disk(d / "disk");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs (needs root): " << std::strerror(errno);
  // After a failed H5Fclose the engine skips HDF5's exit cleanup on purpose (it crashes there),
  // so HDF5's own allocations are still held at exit: not a leak of ours. Under the sanitizer
  // build, LeakSanitizer would turn every ENOSPC exit 2 into its own exit code.
  setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
  int failed_runs = 0;
  // From nothing free to more than a whole run needs (partial + side files + final file), in
  // steps smaller than one side file: the disk fills at every kind of write.
  for (std::uintmax_t free_kb = 0; free_kb <= 2000; free_kb += 125) {
    SCOPED_TRACE("free space " + std::to_string(free_kb) + " KiB");
    const fs::path out = disk.dir / "r.h5";
    for (const auto& e : fs::directory_iterator(disk.dir))
      if (e.path().filename() != "ballast") fs::remove_all(e.path());
    disk.leave_free(free_kb * 1024);
    fs::remove(d / "log");
    const int rc = run(run_args(study, out), d / "log");
    const auto log = slurp(d / "log");
    ASSERT_LT(rc, 128) << "crashed: " << log;
    if (rc == 0) {
      EXPECT_EQ(compare(d / "whole.h5", out), "") << log;
      continue;
    }
    ++failed_runs;
    EXPECT_EQ(rc, 2) << log;
    EXPECT_TRUE(contains(log, "No space left on device")) << log;
    EXPECT_FALSE(fs::exists(out)) << "a failed run left " << out << "\n" << log;
    // Free the space: --resume (or a fresh run when nothing was kept) completes to the same bits.
    disk.free_space();
    auto args = run_args(study, out);
    if (fs::exists(out.string() + ".partial")) {
      EXPECT_TRUE(contains(log, "--resume")) << log;
      args.push_back("--resume");
    }
    ASSERT_EQ(run(args, d / "log"), 0) << slurp(d / "log");
    EXPECT_EQ(compare(d / "whole.h5", out), "");
  }
  EXPECT_GE(failed_runs, 5) << "the disk never filled: the sweep does not test anything";
}

// ---- 2. SIGKILL at every rename, removal and flush ---------------------------------------------

TEST(Durability, KillAtEveryRenameRemovalAndFlushResumesToTheSameBits) {
  const auto d = scratch_dir("killpoints");
  const auto study = side_file_study(d);
  ASSERT_EQ(run(run_args(study, d / "whole.h5"), d / "trace", {"QUADMC_FAULT_TRACE=1"}), 0);
  const auto trace = slurp(d / "trace");
  int points = 0;
  for (std::size_t at = trace.find("fault point "); at != std::string::npos;
       at = trace.find("fault point ", at + 1))
    ++points;
  ASSERT_GE(points, 20) << trace;  // 6 samples: flushes, side-file renames, creation, finalize
  for (int n = 1; n <= points; ++n) {
    SCOPED_TRACE("killed at fault point " + std::to_string(n));
    const fs::path out = d / "k" += std::to_string(n) + ".h5";
    const int rc =
        run(run_args(study, out), d / "log", {test::fault("kill-at-point:" + std::to_string(n))});
    ASSERT_EQ(rc, 128 + SIGKILL) << slurp(d / "log");
    // Killed after the final rename: the file is complete (its partial may still be there).
    if (fs::exists(out)) {
      EXPECT_EQ(compare(d / "whole.h5", out), "");
    }
    if (fs::exists(out) && !fs::exists(out.string() + ".partial")) continue;
    auto args = run_args(study, out);
    if (fs::exists(out.string() + ".partial")) args.push_back("--resume");
    ASSERT_EQ(run(args, d / "log"), 0) << slurp(d / "log");
    EXPECT_EQ(compare(d / "whole.h5", out), "");
    EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  }
}

// ---- 3. flipped bytes in a partial file
// ----------------------------------------------------------

TEST(Durability, FlippedBytesInAPartialAreFoundAndNeverGiveAWrongCompleteFile) {
  const auto d = scratch_dir("flips");
  const auto study = side_file_study(d);
  // A damaged file makes HDF5 fail part-way, after which the engine skips HDF5's exit cleanup
  // (as on a full disk): its held allocations are not our leaks (see the disk-full test).
  setenv("ASAN_OPTIONS", "detect_leaks=0", 1);
  ASSERT_EQ(run(run_args(study, d / "whole.h5"), d / "trace", {"QUADMC_FAULT_TRACE=1"}), 0);
  // Kill after the 4th batch's done flags are on disk: a partial with 4 of 6 samples done.
  const auto trace = slurp(d / "trace");
  int kill_at = 0, seen = 0;
  std::istringstream lines(trace);
  for (std::string line; std::getline(lines, line);)
    if (contains(line, "done flags of a batch flushed") && ++seen == 4)
      kill_at = std::stoi(line.substr(12));
  ASSERT_GT(kill_at, 0) << trace;
  const fs::path pristine = d / "pristine.h5";
  ASSERT_EQ(run(run_args(study, pristine), d / "log",
                {test::fault("kill-at-point:" + std::to_string(kill_at))}),
            128 + SIGKILL);
  const fs::path partial = pristine.string() + ".partial";
  ASSERT_TRUE(fs::exists(partial));
  const auto size = fs::file_size(partial);
  int resumed_whole = 0, refused = 0, reflown = 0;
  // About 60 offsets spread over the whole file (metadata, every dataset, the study text).
  for (std::uintmax_t off = 7; off < size; off += size / 60 + 1) {
    SCOPED_TRACE("byte " + std::to_string(off) + " of " + std::to_string(size));
    const fs::path out = d / "flip.h5";
    const fs::path p = out.string() + ".partial";
    fs::remove_all(out);
    fs::remove_all(p);
    fs::remove_all(p.string() + ".d");
    fs::copy_file(partial, p);
    fs::copy(partial.string() + ".d", p.string() + ".d", fs::copy_options::recursive);
    {
      std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
      f.seekg(static_cast<std::streamoff>(off));
      char c = 0;
      f.get(c);
      f.seekp(static_cast<std::streamoff>(off));
      f.put(static_cast<char>(c ^ 0x5a));
    }
    fs::remove(d / "log");
    const int info = run({"info", p.string()}, d / "log");
    EXPECT_TRUE(info == 0 || info == 2) << "info exited " << info << ": " << slurp(d / "log");
    auto args = run_args(study, out);
    args.push_back("--resume");
    const int rc = run(args, d / "log");
    const auto log = slurp(d / "log");
    ASSERT_LT(rc, 128) << "crashed: " << log;
    if (rc == 0) {
      ++resumed_whole;
      if (contains(log, "fly again")) ++reflown;
      EXPECT_EQ(compare(d / "whole.h5", out), "") << "a wrong file presented as complete\n" << log;
    } else {
      ++refused;
      EXPECT_EQ(rc, 2) << log;
      EXPECT_FALSE(fs::exists(out)) << log;
    }
  }
  std::cout << "flips: " << resumed_whole << " resumed to the right file (" << reflown
            << " re-flying damaged samples), " << refused << " refused\n";
  EXPECT_GT(reflown, 0) << "no flip landed in a done sample's rows";
}

// ---- 4. two writers on one output
// ------------------------------------------------------------------

TEST(Durability, TwoRunsOnOneOutputOneWinsTheOtherNamesIt) {
  const auto d = scratch_dir("two");
  const auto study = (kData / "kill.json").string();
  ASSERT_EQ(run({"run", study, "-o", (d / "whole.h5").string(), "--progress", "none"}, d / "log"),
            0);
  const fs::path out = d / "r.h5";
  const std::vector<std::string> args{"run",        study,  "-o",        out.string(),
                                      "--progress", "none", "--threads", "1"};
  // The first run stops itself after its first committed sample, holding the output's lock: the
  // second is refused, naming the holder; continued, the first finishes the file.
  const pid_t a = spawn(args, d / "a", {test::fault("sigstop-at-commit:1")});
  ASSERT_TRUE(test::wait_stopped(a).stopped) << slurp(d / "a");
  EXPECT_EQ(run(args, d / "b"), 2) << slurp(d / "b");
  const auto lb = slurp(d / "b");
  EXPECT_TRUE(contains(lb, "being written by another quadmc run")) << lb;
  EXPECT_TRUE(contains(lb, "pid " + std::to_string(a) + " on host ")) << lb;
  kill(a, SIGCONT);
  ASSERT_EQ(wait_for(a), 0) << slurp(d / "a");
  EXPECT_EQ(compare(d / "whole.h5", out), "");
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  // Started together, whichever order they take: one writes the file, the other exits 2 (the
  // lock is held, or the finished output exists), and the file is the undisturbed run's.
  for (int trial = 0; trial < 3; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    fs::remove(out);
    fs::remove(d / "a");
    fs::remove(d / "b");
    const pid_t p = spawn(args, d / "a"), q = spawn(args, d / "b");
    const int rp = wait_for(p), rq = wait_for(q);
    EXPECT_TRUE((rp == 0 && rq == 2) || (rp == 2 && rq == 0)) << rp << " " << slurp(d / "a") << "\n"
                                                              << rq << " " << slurp(d / "b");
    EXPECT_EQ(compare(d / "whole.h5", out), "");
    EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  }
}

// ---- 5. the smaller ways
// --------------------------------------------------------------------------

TEST(Durability, ResumeOnACompleteFileOfAnotherStudyIsRefused) {
  const auto d = scratch_dir("other");
  const fs::path out = d / "r.h5";
  ASSERT_EQ(run({"run", (kData / "tiny.json").string(), "-o", out.string(), "--progress", "none"},
                d / "log"),
            0);
  EXPECT_EQ(run({"run", (kData / "kill.json").string(), "-o", out.string(), "--progress", "none",
                 "--resume"},
                d / "log"),
            2);
  EXPECT_TRUE(contains(slurp(d / "log"), "another study")) << slurp(d / "log");
}

TEST(Durability, MergeRefusesAPartialInput) {
  const auto d = scratch_dir("mergepartial");
  const auto study = side_file_study(d);
  auto a0 = run_args(study, d / "s0.h5"), a1 = run_args(study, d / "s1.h5");
  a0.insert(a0.end(), {"--shard", "0/2"});
  a1.insert(a1.end(), {"--shard", "1/2"});
  ASSERT_EQ(run(a0, d / "log"), 0);
  ASSERT_EQ(run(a1, d / "log", {test::fault("kill-at-point:8")}), 128 + SIGKILL);
  ASSERT_TRUE(fs::exists(d / "s1.h5.partial"));
  fs::remove(d / "log");
  EXPECT_EQ(run({"merge", (d / "s0.h5").string(), (d / "s1.h5.partial").string(), "-o",
                 (d / "all.h5").string()},
                d / "log"),
            2);
  EXPECT_TRUE(contains(slurp(d / "log"), "incomplete")) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(d / "all.h5"));
}

TEST(Durability, AnEmptyOutputPathIsRefusedBeforeFlying) {
  const auto d = scratch_dir("emptyo");
  // With progress lines on, a run that flew before refusing would have printed its "done:" line
  // (a wall-time bound could not tell: kill.json flies in about 0.1 s).
  EXPECT_EQ(run({"run", (kData / "kill.json").string(), "-o", "", "--progress", "lines"}, d / "log",
                {}, d),
            2);
  const std::string log = slurp(d / "log");
  EXPECT_TRUE(contains(log, "-o is empty")) << log;
  EXPECT_FALSE(contains(log, "done:")) << log;
  EXPECT_FALSE(contains(log, "progress:")) << log;
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename(), "log") << "left behind: " << e.path();
}

// Variant names are checked up front (at most 63 bytes, the study's rule: a longer one is refused
// with its pointer before anything flies), and names of the full length are stored whole: two
// that differ only in their last byte stay two names.
TEST(Durability, LongVariantNamesAreStoredWholeOrRefusedUpFront) {
  const auto d = scratch_dir("names");
  const auto study = [&](const std::string& a, const std::string& b) {
    std::ofstream(d / "study.json") << R"({"name": "long-names", "seed": 1,
    "base": {"scenario": {"duration": 1.0, "maneuver_start": 0.5}},
    "sampling": {"samples": 1},
    "factors": {"variants": {")" << a
                                    << R"(": {"gyro": true}, ")" << b
                                    << R"(": {"drag": true}}, "reference": ")" << a << R"("}})";
  };
  const fs::path out = d / "r.h5";
  study(std::string(80, 'a'), std::string(63, 'b'));
  EXPECT_EQ(run({"run", (d / "study.json").string(), "-o", out.string(), "--progress", "none"},
                d / "log"),
            2);
  EXPECT_TRUE(contains(slurp(d / "log"), "at most 63 bytes")) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  EXPECT_FALSE(fs::exists(out));

  const std::string a = std::string(62, 'a') + "x", b = std::string(62, 'a') + "y";
  study(a, b);
  ASSERT_EQ(run({"run", (d / "study.json").string(), "-o", out.string(), "--progress", "none"},
                d / "log"),
            0)
      << slurp(d / "log");
  const auto r = io::read_results(out);
  ASSERT_EQ(r.variants.size(), 2u);
  std::vector<std::string> got{r.variants[0].name, r.variants[1].name};
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got[0], a);
  EXPECT_EQ(got[1], b);
}

// SIGTERM (raised by the run itself once its 3rd sample is flown) stops the run as Ctrl-C does:
// what was flown is flushed, exit 130, and the message names --resume.
TEST(Durability, SigtermFlushesAndSaysHowToResume) {
  const auto d = scratch_dir("sigterm");
  const fs::path out = d / "r.h5";
  EXPECT_EQ(run({"run", (kData / "kill.json").string(), "-o", out.string(), "--threads", "1",
                 "--progress", "none", "--flush-every", "1000"},
                d / "log", {test::fault("sigterm-at-sample:3")}),
            130)
      << slurp(d / "log");
  EXPECT_TRUE(contains(slurp(d / "log"), "--resume")) << slurp(d / "log");
  const auto r = io::read_results(out.string() + ".partial");
  std::uint64_t done = 0;
  for (std::uint64_t k = 0; k < r.sample_count; ++k) done += r.sample_done(k);
  EXPECT_GE(done, 3u);
  EXPECT_LT(done, r.sample_count);
}

// The largest limit a study may set (1e9 s; the runner counts in nanoseconds) is no limit at all:
// it used to overflow the duration_cast and mark every run timeout. Above it: refused up front.
TEST(Durability, AHugeRunTimeLimitIsNoLimit) {
  const auto d = scratch_dir("timelimit");
  const auto study = [&](const char* limit) {
    std::ofstream(d / "study.json") << R"({"name": "long-limit", "seed": 1,
    "base": {"scenario": {"duration": 1.0, "maneuver_start": 0.5}},
    "sampling": {"samples": 1}, "factors": {"one_at_a_time": ["drag"]},
    "outputs": {"run_time_limit_s": )"
                                    << limit << "}}";
  };
  study("1e9");
  ASSERT_EQ(
      run({"run", (d / "study.json").string(), "-o", (d / "r.h5").string(), "--progress", "none"},
          d / "log"),
      0)
      << slurp(d / "log");
  for (const auto st : io::read_results(d / "r.h5").status) EXPECT_EQ(st, 0);
  study("1e10");
  EXPECT_EQ(
      run({"run", (d / "study.json").string(), "-o", (d / "r2.h5").string(), "--progress", "none"},
          d / "log"),
      2);
  EXPECT_TRUE(contains(slurp(d / "log"), "/outputs/run_time_limit_s")) << slurp(d / "log");
}

TEST(Durability, InfoListsFailedRuns) {
  const auto d = scratch_dir("infofailed");
  // A 4 Hz controller cannot hold the vehicle: it tips over or crashes (a vehicle too heavy to
  // lift, used before, is now refused up front by the study's checks).
  std::ofstream(d / "study.json") << R"({"name": "slow-control", "seed": 1,
    "base": {"scenario": {"duration": 2.0, "maneuver_start": 0.2}, "controller": {"rate_hz": 4}},
    "sampling": {"samples": 2}, "factors": {"one_at_a_time": ["drag"]}})";
  ASSERT_EQ(
      run({"run", (d / "study.json").string(), "-o", (d / "r.h5").string(), "--progress", "none"},
          d / "log"),
      1)
      << slurp(d / "log");
  ASSERT_EQ(run({"info", (d / "r.h5").string()}, d / "info"), 0);
  const auto info = slurp(d / "info");
  // Counts per status, then one line per failed run: sample, variant, status, message.
  EXPECT_TRUE(contains(info, "tilt_exceeded: 2")) << info;
  EXPECT_TRUE(contains(info, "crashed: 2")) << info;
  EXPECT_TRUE(contains(info, "failed runs  4")) << info;
  EXPECT_TRUE(contains(info, "simplified       tilt_exceeded  rotor axis")) << info;
  EXPECT_TRUE(contains(info, "drag             crashed        altitude after lift-off")) << info;
}

// A run stopped (not ended) after its first committed sample still holds its partial file:
// `quadmc info` says it is running, not that it is damaged.
TEST(Durability, APartialHeldByALiveRunIsNotCalledDamaged) {
  const auto d = scratch_dir("held");
  const fs::path out = d / "r.h5";
  const pid_t pid = spawn({"run", (kData / "kill.json").string(), "-o", out.string(), "--threads",
                           "1", "--progress", "none"},
                          d / "log", {test::fault("sigstop-at-commit:1")});
  ASSERT_TRUE(test::wait_stopped(pid).stopped) << slurp(d / "log");
  const int rc = run({"info", out.string() + ".partial"}, d / "info");
  kill(pid, SIGKILL);
  wait_for(pid);
  const auto info = slurp(d / "info");
  EXPECT_NE(rc, 0) << info;
  EXPECT_FALSE(contains(info, "damaged")) << info;
  EXPECT_TRUE(contains(info, "running")) << info;
}

// ---- numerics policy --------------------------------------------------------

// Sets metric energy_J of run `row` to `value` and its sample's checksum to match, as a file
// written by another numerics version would hold it (not damage).
void rewrite_metric(const fs::path& file, std::uint64_t row, double value) {
  auto r = io::read_results(file);
  const auto m = r.metric_index("energy_J");
  r.metrics[m][row] = value;
  const std::uint64_t k = row / r.variants.size();
  const std::uint64_t sum = io::sample_checksum(r, k);
  io::h5::Handle f = io::h5::open_file(file, true);
  {
    io::h5::Handle ds = io::h5::open_dataset(f, "metrics/energy_J");
    io::h5::write_rows(ds, H5T_NATIVE_DOUBLE, row, 1, 1, &value);
    io::h5::Handle cs = io::h5::open_dataset(f, "runs/checksum");
    io::h5::write_rows(cs, H5T_NATIVE_UINT64, k, 1, 1, &sum);
  }
  f.close(file.string());
}

TEST(Numerics, RerunOfAnotherNumericsVersionSaysSoAndComparesWithinTheTolerance) {
  const auto d = scratch_dir("numerics");
  const fs::path res = d / "r.h5";
  ASSERT_EQ(run({"run", (kData / "tiny.json").string(), "-o", res.string(), "--progress", "none"},
                d / "log"),
            0);
  EXPECT_EQ(io::read_results(res).numerics_version, kNumericsVersion);
  const auto rerun = [&](const char* out) {
    fs::remove(d / "log");
    const int rc = run(
        {"rerun", res.string(), "--sample", "1", "-o", (d / out).string(), "--force"}, d / "log");
    return std::make_pair(rc, slurp(d / "log"));
  };
  // Same numerics version: bit for bit.
  auto [rc, log] = rerun("a.h5");
  EXPECT_EQ(rc, 0) << log;
  EXPECT_FALSE(contains(log, "NOTE")) << log;
  // Another numerics version: said plainly, and compared within the tolerance.
  {
    io::h5::Handle f = io::h5::open_file(res, true);
    io::h5::set_attr(f, "numerics_version", std::int64_t{kNumericsVersion + 1});
    f.close(res.string());
  }
  const std::uint64_t row = 1 * 4 + 2;
  const double stored =
      io::read_results(res).metrics[io::read_results(res).metric_index("energy_J")][row];
  rewrite_metric(res, row, stored * (1 + 1e-9));  // far inside 1e-6
  std::tie(rc, log) = rerun("b.h5");
  EXPECT_EQ(rc, 0) << log;
  EXPECT_TRUE(contains(log, "NOTE: ")) << log;
  EXPECT_TRUE(contains(log, "numerics version " + std::to_string(kNumericsVersion + 1))) << log;
  EXPECT_TRUE(contains(log, "within the cross-numerics tolerance")) << log;
  EXPECT_FALSE(contains(log, "damaged")) << log;
  rewrite_metric(res, row, stored * (1 + 1e-4));  // beyond it
  std::tie(rc, log) = rerun("c.h5");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_TRUE(contains(log, "MISMATCH wind energy_J")) << log;
  // No attribute at all: version 1.
  {
    io::h5::Handle f = io::h5::open_file(res, true);
    ASSERT_GE(H5Adelete(f, "numerics_version"), 0);
    f.close(res.string());
  }
  EXPECT_EQ(io::read_results(res).numerics_version, 1);
  rewrite_metric(res, row, stored * (1 + 1e-9));
  std::tie(rc, log) = rerun("d.h5");
  EXPECT_EQ(rc, kNumericsVersion == 1 ? 1 : 0) << log;  // version 1 = this engine: bit for bit
  EXPECT_EQ(contains(log, "NOTE: "), kNumericsVersion != 1) << log;
}

}  // namespace
}  // namespace quadmc::runner
