// End to end through the real `quadmc` executable: thread determinism, SIGKILL at several points
// then --resume, Ctrl-C, shards + merge, rerun (and its detection of a changed metric), exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include "quadmc/io/h5.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/io/sha256.hpp"
#include "support/process.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;

const fs::path kData = fs::path(QUADMC_SOURCE_DIR) / "tests/engine/runner/data";

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "cli" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using test::slurp;
using test::wait_for;

// Starts `quadmc args...` (extra environment `env`) with stdout+stderr to `log`; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log,
            const std::vector<std::string>& env = {}) {
  return test::spawn(QUADMC_CLI, args, log, env);
}

int run(const std::vector<std::string>& args, const fs::path& log,
        const std::vector<std::string>& env = {}) {
  return wait_for(spawn(args, log, env));
}

// A finished `quadmc run` exits 0 (every flight ok) or 1 (some flights failed, recorded in the
// file): both leave a complete file. These tests are about the runner, not about the physics.
bool finished(int rc) {
  return rc == 0 || rc == 1;
}

std::uint64_t done_samples(const fs::path& partial) {
  if (!fs::exists(partial)) return 0;
  const auto r = io::read_results(partial);
  std::uint64_t n = 0;
  for (std::uint64_t k = 0; k < r.sample_count; ++k) n += r.sample_done(k);
  return n;
}

void expect_same(const fs::path& a, const fs::path& b) {
  const auto ra = io::read_results(a), rb = io::read_results(b);
  const auto d = io::differences(ra, rb);
  EXPECT_TRUE(d.empty()) << a << " vs " << b << ": " << ::testing::PrintToString(d);
  for (const auto k : ra.trajectory_samples) {
    const auto ta = io::read_trajectories(a, k), tb = io::read_trajectories(b, k);
    ASSERT_EQ(ta.size(), tb.size());
    for (std::size_t v = 0; v < ta.size(); ++v) {
      ASSERT_EQ(ta[v].signals.size(), tb[v].signals.size());
      for (std::size_t s = 0; s < ta[v].signals.size(); ++s)
        EXPECT_EQ(0, std::memcmp(ta[v].signals[s].data.data(), tb[v].signals[s].data.data(),
                                 ta[v].signals[s].data.size() * sizeof(double)))
            << "trajectory " << k << "/" << ta[v].variant << "/" << ta[v].signals[s].name;
    }
  }
}

TEST(Cli, OneAndTwoThreadsGiveIdenticalFiles) {
  const auto d = scratch_dir("threads");
  const auto study = (kData / "tiny.json").string();
  ASSERT_EQ(
      run({"run", study, "-o", (d / "t1.h5").string(), "--threads", "1", "--progress", "none"},
          d / "log"),
      0)
      << slurp(d / "log");
  ASSERT_TRUE(finished(run({"run", study, "-o", (d / "t2.h5").string(), "--threads", "2",
                            "--progress", "none", "--flush-every", "1"},
                           d / "log")));
  expect_same(d / "t1.h5", d / "t2.h5");
  const auto r = io::read_results(d / "t1.h5");
  EXPECT_EQ(r.run_count(), 24u);
  // The reference's own difference metrics are exactly zero; the others' are not.
  const auto e1 = r.metrics[r.metric_index("e_rotor1")];
  for (std::uint64_t k = 0; k < r.run_count(); ++k) {
    if (r.status[k] != 0 || r.status[r.sample_id[k] * 4 + r.reference_variant] != 0) continue;
    if (r.variant_id[k] == r.reference_variant) {
      EXPECT_EQ(e1[k], 0.0);
    } else if (r.variants[r.variant_id[k]].factors.wind) {
      EXPECT_GT(e1[k], 0.0);
    }
  }
}

TEST(Cli, ExistingOutputNeedsForceAndPartialNeedsResume) {
  const auto d = scratch_dir("force");
  const auto study = (kData / "tiny.json").string();
  const auto out = (d / "r.h5").string();
  ASSERT_TRUE(finished(run({"run", study, "-o", out, "--progress", "none"}, d / "log")));
  EXPECT_EQ(run({"run", study, "-o", out, "--progress", "none"}, d / "log"), 2);
  EXPECT_NE(slurp(d / "log").find("--force"), std::string::npos);
  EXPECT_TRUE(finished(run({"run", study, "-o", out, "--progress", "none", "--force"}, d / "log")));
}

// SIGKILL a running child at several points of its work (each resumed run is killed again:
// during start-up, after a number of committed samples, between a batch's rows and its done
// flags), then finish with --resume: every dataset equals an uninterrupted run's, bit for bit.
TEST(Cli, KilledRunsResumeToTheUninterruptedResult) {
  const auto d = scratch_dir("kill");
  const auto study = (kData / "kill.json").string();
  ASSERT_TRUE(finished(
      run({"run", study, "-o", (d / "whole.h5").string(), "--progress", "none"}, d / "log")))
      << slurp(d / "log");
  const fs::path out = d / "killed.h5";
  const fs::path partial = out.string() + ".partial";
  std::vector<std::string> args{"run", study,        "-o",   out.string(),    "--threads",
                                "1",   "--progress", "none", "--flush-every", "2"};
  // Point 1 of a fresh run is the creation of the partial file; "rows of a batch flushed" is
  // the moment between a batch's rows and its done flags; commits are counted in each (resumed)
  // process from its start.
  const char* schedule[] = {"kill-at-point:1", "kill-at-commit:3",
                            "kill-at-point:rows of a batch flushed", "kill-at-commit:10",
                            "kill-at-commit:12"};
  int kills_mid_run = 0;
  std::uint64_t last_done = 0;
  for (const char* fault : schedule) {
    SCOPED_TRACE(fault);
    auto a = args;
    if (fs::exists(partial)) a.push_back("--resume");
    ASSERT_EQ(run(a, d / "log", {test::fault(fault)}), 128 + SIGKILL) << slurp(d / "log");
    const auto done = done_samples(partial);
    EXPECT_GE(done, last_done) << "a resumed run lost finished samples";
    last_done = done;
    if (done > 0 && done < 40) ++kills_mid_run;
  }
  EXPECT_GE(last_done, 3u + 10 + 12);  // no resumed run lost what the one before committed
  EXPECT_EQ(kills_mid_run, 4) << "every kill after the first leaves finished samples on disk";
  auto a = args;
  a.push_back("--resume");
  ASSERT_TRUE(finished(run(a, d / "log"))) << slurp(d / "log");
  EXPECT_FALSE(fs::exists(partial));
  expect_same(d / "whole.h5", out);
}

// Ctrl-C (SIGINT, raised by the run itself once its 5th sample is flown) with no batch of 1000
// filled: the run flushes what it flew, exits 130 naming --resume, and resumes to the bits of an
// uninterrupted run.
TEST(Cli, CtrlCFlushesAndSaysHowToResume) {
  const auto d = scratch_dir("sigint");
  const auto study = (kData / "kill.json").string();
  ASSERT_TRUE(finished(
      run({"run", study, "-o", (d / "whole.h5").string(), "--threads", "1", "--progress", "none"},
          d / "log")));
  const fs::path out = d / "r.h5";
  const fs::path partial = out.string() + ".partial";
  fs::remove(d / "log");
  ASSERT_EQ(run({"run", study, "-o", out.string(), "--threads", "1", "--progress", "none",
                 "--flush-every", "1000"},
                d / "log", {test::fault("sigint-at-sample:5")}),
            130)
      << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("--resume"), std::string::npos) << slurp(d / "log");
  // Flushed on the way out even though no batch of 1000 had filled: the 5 samples, rounded up to
  // the whole lockstep group the 5th was flown in (one thread: no other task was flying; a
  // group is at most 8 samples, samples_per_batch).
  const auto done = done_samples(partial);
  EXPECT_GE(done, 5u);
  EXPECT_LT(done, 5u + 8);
  ASSERT_TRUE(finished(
      run({"run", study, "-o", out.string(), "--resume", "--progress", "none"}, d / "log")));
  expect_same(d / "whole.h5", out);
}

TEST(Cli, ShardsMergeIntoTheSingleMachineFile) {
  const auto d = scratch_dir("shards");
  const auto study = (kData / "tiny.json").string();
  ASSERT_TRUE(finished(
      run({"run", study, "-o", (d / "all.h5").string(), "--progress", "none"}, d / "log")));
  for (const char* k : {"0", "1", "2"})
    ASSERT_TRUE(finished(run({"run", study, "-o", (d / (std::string("s") + k + ".h5")).string(),
                              "--shard", std::string(k) + "/3", "--progress", "none"},
                             d / "log")));
  ASSERT_EQ(run({"merge", (d / "s2.h5").string(), (d / "s0.h5").string(), (d / "s1.h5").string(),
                 "-o", (d / "merged.h5").string()},
                d / "log"),
            0)
      << slurp(d / "log");
  expect_same(d / "all.h5", d / "merged.h5");
  // A gap is refused.
  EXPECT_EQ(
      run({"merge", (d / "s0.h5").string(), (d / "s1.h5").string(), "-o", (d / "gap.h5").string()},
          d / "log"),
      2);
}

TEST(Cli, RerunReproducesEveryMetricAndWritesFullTrajectories) {
  const auto d = scratch_dir("rerun");
  const auto study = (kData / "tiny.json").string();
  const fs::path res = d / "r.h5";
  ASSERT_TRUE(finished(run({"run", study, "-o", res.string(), "--progress", "none"}, d / "log")));
  const fs::path out = d / "s1.h5";
  ASSERT_EQ(run({"rerun", res.string(), "--sample", "1", "-o", out.string(), "--csv",
                 (d / "csv").string()},
                d / "log"),
            0)
      << slurp(d / "log");
  EXPECT_NE(slurp(d / "log").find("identical bit for bit"), std::string::npos);
  {
    std::ifstream csv(d / "csv" / "sample_1_gyro+wind.csv");
    std::string header, first;
    std::getline(csv, header);
    std::getline(csv, first);
    EXPECT_EQ(header.rfind("t[s],position_x[m],position_y[m],position_z[m],", 0), 0u) << header;
    EXPECT_NE(header.find("rotor_speed_4[rad/s]"), std::string::npos) << header;
    EXPECT_EQ(first.rfind("0,", 0), 0u) << first;  // t = 0 first
  }
  // Full trajectories (every step) agree with the stored decimated ones at every 10th step.
  const auto stored = io::read_trajectories(res, 1);
  const auto full = io::read_trajectories(out, 1);
  ASSERT_EQ(stored.size(), 4u);
  ASSERT_EQ(full.size(), 4u);
  for (std::size_t v = 0; v < 4; ++v) {
    const auto* ts = stored[v].find("rotor_speed");
    const io::Trajectory* match = nullptr;
    for (const auto& f : full)
      if (f.variant == stored[v].variant) match = &f;
    ASSERT_NE(match, nullptr);
    const auto* tf = match->find("rotor_speed");
    ASSERT_EQ(tf->rows(), 2001u);  // 2 s at dt = 1 ms, plus t = 0
    for (std::size_t i = 0; i + 1 < ts->rows(); ++i)
      for (int c = 0; c < 4; ++c) EXPECT_EQ(ts->data[i * 4 + c], tf->data[i * 10 * 4 + c]);
    EXPECT_EQ(match->find("position")->width, 3u);
    EXPECT_EQ(match->factors, stored[v].factors);
  }
  // One variant only (its reference is flown too, for the difference metrics).
  ASSERT_EQ(run({"rerun", res.string(), "--sample", "4", "--variant", "gyro", "-o",
                 (d / "s4.h5").string()},
                d / "log"),
            0);
  // Change one stored metric by one ulp: the rerun names it and exits 1.
  {
    io::h5::Handle f = io::h5::open_file(res, true);
    io::h5::Handle ds = io::h5::open_dataset(f, "metrics/energy_J");
    double v = 0;
    const std::uint64_t row = 1 * 4 + 2;
    io::h5::read_rows(ds, H5T_NATIVE_DOUBLE, row, 1, 1, &v);
    v = std::nextafter(v, 1e300);
    io::h5::write_rows(ds, H5T_NATIVE_DOUBLE, row, 1, 1, &v);
  }
  fs::remove(d / "log");
  EXPECT_EQ(run({"rerun", res.string(), "--sample", "1", "-o", out.string(), "--force"}, d / "log"),
            1);
  const auto log = slurp(d / "log");
  EXPECT_NE(log.find("MISMATCH wind energy_J"), std::string::npos) << log;
}

TEST(Cli, FailedRunsAreRecordedAndSetTheExitCode) {
  const auto d = scratch_dir("fail");
  // A wall-time limit far below a flight's duration: every run stops with status timeout.
  std::ofstream(d / "study.json") << R"({"name": "timeouts", "seed": 1,
    "base": {"scenario": {"duration": 3.0, "maneuver_start": 1.0}},
    "sampling": {"samples": 2}, "factors": {"one_at_a_time": ["drag"]},
    "outputs": {"run_time_limit_s": 1e-9}})";
  ASSERT_EQ(
      run({"run", (d / "study.json").string(), "-o", (d / "r.h5").string(), "--progress", "none"},
          d / "log"),
      1)
      << slurp(d / "log");
  const auto r = io::read_results(d / "r.h5");
  for (std::uint64_t k = 0; k < r.run_count(); ++k) {
    EXPECT_EQ(r.status_names.at(r.status[k]), "timeout");
    EXPECT_NE(r.message[k].find("wall-time limit"), std::string::npos);
    EXPECT_TRUE(std::isnan(r.metrics[r.metric_index("e_rotor1")][k]));
    EXPECT_GT(r.metrics[r.metric_index("failure_time")][k], 0.0);
  }
  EXPECT_EQ(run({"info", (d / "r.h5").string()}, d / "info"), 0);
  EXPECT_NE(slurp(d / "info").find("timeout: 4"), std::string::npos) << slurp(d / "info");
}

// A file of numerics version 2 has no metric windows in its study (its metrics were over the
// whole phases): rerun rebuilds that study's canonical form and flies it with all windows 0, so
// it compares within the cross-numerics tolerance instead of refusing the file. The run also
// stores the study's warnings (here: the empty windows of a 3 s flight at their defaults).
TEST(Cli, RerunOfAFileWithoutMetricWindowsFliesTheWholePhases) {
  const auto d = scratch_dir("windows");
  const std::string body = R"("seed": 4, "sampling": {"samples": 1},
    "factors": {"one_at_a_time": ["drag"]}})";
  std::ofstream(d / "whole.json") << R"({"name": "whole",
    "base": {"scenario": {"duration": 3.0, "maneuver_start": 1.0},
             "metrics": {"window_start": 0.0, "hover_window_start": 0.0, "maneuver_skip": 0.0}},)"
                                  << body;
  ASSERT_EQ(
      run({"run", (d / "whole.json").string(), "-o", (d / "r.h5").string(), "--progress", "none"},
          d / "log"),
      0)
      << slurp(d / "log");
  EXPECT_EQ(io::read_results(d / "r.h5").study_warnings, "[]");
  // The file as version 2 wrote it: no base.metrics in study_json, version 2.
  auto study = nlohmann::json::parse(io::read_results(d / "r.h5").study_json);
  study["base"].erase("metrics");
  {
    io::h5::Handle f = io::h5::open_file(d / "r.h5", true);
    io::h5::set_attr(f, "study_json", study.dump());
    io::h5::set_attr(f, "study_sha256", io::sha256_hex(study.dump()));
    io::h5::set_attr(f, "numerics_version", std::int64_t{2});
    f.close((d / "r.h5").string());
  }
  EXPECT_EQ(run({"rerun", (d / "r.h5").string(), "--sample", "0", "-o", (d / "b.h5").string()},
                d / "rerun"),
            0)
      << slurp(d / "rerun");
  EXPECT_NE(slurp(d / "rerun").find("within the cross-numerics tolerance"), std::string::npos)
      << slurp(d / "rerun");
  // The same flights with the default windows: a 3 s flight leaves both windows empty.
  std::ofstream(d / "default.json") << R"({"name": "default",
    "base": {"scenario": {"duration": 3.0, "maneuver_start": 1.0}},)"
                                    << body;
  ASSERT_EQ(
      run({"run", (d / "default.json").string(), "-o", (d / "c.h5").string(), "--progress", "none"},
          d / "log2"),
      0);
  EXPECT_NE(slurp(d / "log2").find("/base/metrics/maneuver_skip"), std::string::npos)
      << slurp(d / "log2");
  const auto c = io::read_results(d / "c.h5");
  const auto warnings = nlohmann::json::parse(c.study_warnings);
  ASSERT_EQ(warnings.size(), 2u) << c.study_warnings;
  EXPECT_EQ(warnings[0]["pointer"], "/base/metrics/hover_window_start");
  EXPECT_TRUE(std::isnan(c.metrics[c.metric_index("rms_velocity_error")][0]));
  EXPECT_FALSE(std::isnan(c.metrics[c.metric_index("e_rotor1")][1]));
}

// validate's estimate: a 1e-9 s step (5.6e9 steps per 6 s flight) is judged by
// a bounded probe instead of flown; it would time out every run and needs terabytes, so validate
// and run refuse it (exit 2, naming memory and --allow-large) and run creates no file;
// --allow-large turns the refusal into warnings. A study whose runs all exceed
// run_time_limit_s is valid, with the warning.
TEST(Cli, ValidateIsBoundedAndRefusesAStudyTheMachineCannotHold) {
  const auto d = scratch_dir("resources");
  auto smoke = nlohmann::json::parse(slurp(fs::path(QUADMC_SOURCE_DIR) / "studies/smoke.json"));
  smoke.erase("$schema");
  auto tiny = smoke;
  tiny["base"]["integrator"]["dt"] = 1e-9;
  const std::string tiny_study = (d / "tiny.json").string();
  std::ofstream(tiny_study) << tiny.dump();
  auto limited = smoke;
  limited["outputs"]["run_time_limit_s"] = 1e-4;
  const std::string limited_study = (d / "limited.json").string();
  std::ofstream(limited_study) << limited.dump();

  const fs::path log = d / "log";
  fs::remove(log);
  EXPECT_EQ(run({"validate", tiny_study, "--threads", "2"}, log), 2) << slurp(log);
  std::string text = slurp(log);
  EXPECT_NE(text.find("/outputs/run_time_limit_s: every run would exceed it"), std::string::npos)
      << text;
  EXPECT_NE(text.find("of memory"), std::string::npos) << text;
  EXPECT_NE(text.find("--allow-large"), std::string::npos) << text;

  fs::remove(log);
  const fs::path out = d / "tiny.h5";
  EXPECT_EQ(run({"run", tiny_study, "-o", out.string(), "--progress", "none"}, log), 2)
      << slurp(log);
  EXPECT_NE(slurp(log).find("of memory"), std::string::npos) << slurp(log);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));

  fs::remove(log);
  EXPECT_EQ(run({"validate", tiny_study, "--threads", "2", "--allow-large"}, log), 0) << slurp(log);
  EXPECT_NE(slurp(log).find("warning: needs about"), std::string::npos) << slurp(log);

  fs::remove(log);
  EXPECT_EQ(run({"validate", limited_study}, log), 0) << slurp(log);
  EXPECT_NE(slurp(log).find("every run would exceed it"), std::string::npos) << slurp(log);
}

}  // namespace
}  // namespace quadmc::runner
