#include "quadmc/runner/batch.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "quadmc/random/stream.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;

constexpr std::uint64_t kSamples = 40;
constexpr std::uint32_t kVariants = 2;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "runner";
  fs::create_directories(dir);
  fs::remove(dir / name);
  fs::remove(dir / (name + ".partial"));
  fs::remove_all(dir / (name + ".partial.d"));
  return dir / name;
}

io::Results skeleton() {
  io::Results r;
  r.engine_version = "test";
  r.git_commit = "test";
  r.study_json = "{}";
  r.study_sha256 = "x";
  r.sample_count = kSamples;
  r.variants = {{"simplified", {}}, {"gyro", {true}}};
  r.status_names = {"ok", "diverged"};
  r.metric_specs = {{"a", "1", "a"}, {"b", "1", "b"}};
  io::allocate_rows(r);
  return r;
}

// A stand-in for a flight: a pure function of the sample index that takes a sample-dependent
// time, so completion order differs from index order and between thread counts.
std::optional<io::SampleRows> fake_sample(std::uint64_t k) {
  random::Stream rng(7, k, random::Purpose::test);
  std::this_thread::sleep_for(std::chrono::microseconds(200 + rng.next_u64() % 3000));
  io::SampleRows s;
  s.sample = k;
  for (std::uint32_t v = 0; v < kVariants; ++v) {
    io::RunRow r;
    r.status = (k % 7 == 3 && v == 1) ? 1 : 0;
    r.message = r.status ? "diverged" : "";
    r.wall_time_s = 1e-3;
    r.metrics = {rng.normal(), rng.uniform()};
    s.runs.push_back(r);
  }
  return s;
}

// Groups of samples (BatchOptions::fly_group): what each task got, for the checks below.
struct GroupLog {
  std::mutex mutex;
  std::vector<std::vector<std::uint64_t>> tasks;
};

io::Results run_all(const fs::path& out, int threads, std::size_t flush, std::size_t group = 1,
                    GroupLog* log = nullptr) {
  auto file = io::PartialFile::create(fs::path(out.string() + ".partial"), skeleton());
  std::vector<std::uint64_t> samples;
  for (std::uint64_t k = 0; k < kSamples; ++k) samples.push_back(k);
  BatchOptions o;
  o.threads = threads;
  o.flush_samples = flush;
  if (group > 1) {
    o.group = group;
    o.fly_group = [log](std::span<const std::uint64_t> ks) {
      {
        std::lock_guard lock(log->mutex);
        log->tasks.emplace_back(ks.begin(), ks.end());
      }
      std::vector<std::optional<io::SampleRows>> rows;
      for (const auto k : ks) rows.push_back(fake_sample(k));
      return rows;
    };
  }
  const auto summary = run_batch(
      samples, fake_sample, [&](std::span<const io::SampleRows> b) { file.write(b); }, o, nullptr);
  EXPECT_EQ(summary.samples_done, kSamples);
  EXPECT_EQ(summary.runs_done, kSamples * kVariants);
  EXPECT_EQ(summary.runs_failed, 6u);  // k = 3, 10, 17, 24, 31, 38
  EXPECT_FALSE(summary.interrupted);
  file.finalize(out);
  return io::read_results(out);
}

TEST(Batch, OneAndTwoThreadsGiveIdenticalDatasets) {
  const auto a = run_all(scratch("t1.h5"), 1, 5);
  const auto b = run_all(scratch("t2.h5"), 2, 3);
  EXPECT_TRUE(io::differences(a, b).empty()) << ::testing::PrintToString(io::differences(a, b));
  for (auto d : a.done) EXPECT_EQ(d, 1);
}

// Tasks of several consecutive samples (the lockstep batches of several samples) give what one
// sample per task gives; each sample is flown once, in a task of at most `group` samples, and no
// larger than a thread's share of the list.
TEST(Batch, GroupsOfSamplesGiveWhatOneByOneGives) {
  const auto one = run_all(scratch("g1.h5"), 2, 4);
  for (const std::size_t group : {3u, 8u, 64u}) {
    GroupLog log;
    const auto grouped = run_all(scratch("g" + std::to_string(group) + ".h5"), 2, 4, group, &log);
    EXPECT_TRUE(io::differences(one, grouped).empty()) << group;
    std::vector<int> seen(kSamples, 0);
    const std::size_t cap = std::min<std::size_t>(group, kSamples / 2);  // 2 threads
    for (const auto& t : log.tasks) {
      ASSERT_FALSE(t.empty());
      EXPECT_LE(t.size(), cap) << group;
      for (std::size_t i = 0; i < t.size(); ++i) {
        ++seen[t[i]];
        if (i > 0) {
          EXPECT_EQ(t[i], t[i - 1] + 1) << "consecutive samples";
        }
      }
    }
    for (const int n : seen) EXPECT_EQ(n, 1) << group;
    EXPECT_EQ(log.tasks.size(), (kSamples + cap - 1) / cap) << group;
  }
}

TEST(Batch, InterruptFlushesWhatIsDoneAndResumeCompletesIdentically) {
  const auto reference = run_all(scratch("whole.h5"), 2, 64);
  const fs::path out = scratch("interrupted.h5");
  const fs::path partial(out.string() + ".partial");
  std::atomic<bool> stop{false};
  std::atomic<int> started{0};
  {
    auto file = io::PartialFile::create(partial, skeleton());
    std::vector<std::uint64_t> samples;
    for (std::uint64_t k = 0; k < kSamples; ++k) samples.push_back(k);
    BatchOptions o;
    o.threads = 2;
    o.flush_samples = 4;
    o.interrupt = &stop;
    auto fly = [&](std::uint64_t k) -> std::optional<io::SampleRows> {
      if (++started == 15) stop = true;        // like Ctrl-C part-way through
      if (stop && k % 2) return std::nullopt;  // a flight cut short is not written
      return fake_sample(k);
    };
    const auto s = run_batch(
        samples, fly, [&](std::span<const io::SampleRows> b) { file.write(b); }, o, nullptr);
    EXPECT_TRUE(s.interrupted);
    EXPECT_LT(s.samples_done, kSamples);
    EXPECT_GT(s.samples_done, 0u);
  }
  // Resume: reopen, run only what is missing.
  auto file = io::PartialFile::open(partial);
  std::vector<std::uint64_t> missing;
  for (std::uint64_t k = 0; k < kSamples; ++k)
    if (!file.contents().sample_done(k)) missing.push_back(k);
  EXPECT_FALSE(missing.empty());
  BatchOptions o;
  o.threads = 1;
  run_batch(
      missing, fake_sample, [&](std::span<const io::SampleRows> b) { file.write(b); }, o, nullptr);
  file.finalize(out);
  const auto resumed = io::read_results(out);
  EXPECT_TRUE(io::differences(reference, resumed).empty())
      << ::testing::PrintToString(io::differences(reference, resumed));
}

TEST(Batch, AnExceptionInASampleStopsTheBatchAndPropagates) {
  std::vector<std::uint64_t> samples{0, 1, 2, 3};
  std::size_t flushed = 0;
  auto fly = [](std::uint64_t k) -> std::optional<io::SampleRows> {
    if (k == 2) throw std::logic_error("bug in sample 2");
    return fake_sample(k);
  };
  BatchOptions o;
  o.threads = 2;
  EXPECT_THROW(run_batch(
                   samples, fly, [&](std::span<const io::SampleRows> b) { flushed += b.size(); }, o,
                   nullptr),
               std::logic_error);
  EXPECT_LE(flushed, 3u);
}

// A partial file's done flags reach the disk with the next batch's fsync, or with an empty batch
// (PartialFile::write): run_batch gives one after rows were written and before it returns or the
// flush period passes -- never two in a row, never before any rows.
TEST(Batch, AnEmptyBatchSyncsOnlyAfterRows) {
  std::vector<std::uint64_t> samples{0, 1, 2, 3, 4};
  std::vector<std::size_t> calls;
  BatchOptions o;
  o.threads = 2;
  o.flush_samples = 1;
  o.flush_seconds = 0.002;
  run_batch(
      samples, fake_sample, [&](std::span<const io::SampleRows> b) { calls.push_back(b.size()); },
      o, nullptr);
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.back(), 0u) << "the rows last written were not synced";
  std::size_t rows = 0;
  for (std::size_t i = 0; i < calls.size(); ++i) {
    rows += calls[i];
    if (calls[i] == 0) {
      EXPECT_GT(i, 0u);
      if (i > 0) {
        EXPECT_GT(calls[i - 1], 0u) << "two syncs in a row at call " << i;
      }
    }
  }
  EXPECT_EQ(rows, samples.size());
}

TEST(Batch, ProgressLinesEndWithASummary) {
  std::ostringstream os;
  Progress p(ProgressMode::lines, 8, os);
  std::vector<std::uint64_t> samples{0, 1, 2, 3};
  BatchOptions o;
  o.threads = 1;
  run_batch(
      samples, fake_sample, [](std::span<const io::SampleRows>) {}, o, &p);
  EXPECT_NE(os.str().find("done: 8 of 8 runs"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("1 failed"), std::string::npos) << os.str();
}

}  // namespace
}  // namespace quadmc::runner
