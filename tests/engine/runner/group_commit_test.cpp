// The writer's group commit (group_commit.cpp) on its own: what it counts, when it is full, and
// what each flush hands the sink. No flush is due by time here (flush_seconds is infinite), so
// nothing depends on the clock.
#include "../engine/src/runner/group_commit.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace quadmc::runner {
namespace {

io::SampleRows sample(std::uint64_t k, std::vector<std::int32_t> statuses) {
  io::SampleRows s;
  s.sample = k;
  for (const auto st : statuses) s.runs.push_back(io::RunRow{st, 0.0, "", {1.0}});
  return s;
}

struct Recorded {
  std::vector<std::vector<std::uint64_t>> calls;  // the samples of each sink call
  Sink sink() {
    return [this](std::span<const io::SampleRows> rows) {
      std::vector<std::uint64_t> ks;
      for (const auto& r : rows) ks.push_back(r.sample);
      calls.push_back(ks);
    };
  }
};

BatchOptions every(std::size_t samples) {
  BatchOptions o;
  o.flush_samples = samples;
  o.flush_seconds = std::numeric_limits<double>::infinity();
  return o;
}

TEST(GroupCommit, IsFullAtFlushSamplesAndWritesWhatWaitsInOneCall) {
  Recorded r;
  const Sink sink = r.sink();
  GroupCommit writer(sink, every(2), nullptr);
  EXPECT_FALSE(writer.due());
  writer.take(sample(4, {0}));
  EXPECT_FALSE(writer.full());
  writer.take(sample(5, {0}));
  EXPECT_TRUE(writer.full());
  writer.flush();
  EXPECT_FALSE(writer.full());
  ASSERT_EQ(r.calls.size(), 1u);
  EXPECT_EQ(r.calls[0], (std::vector<std::uint64_t>{4, 5}));
}

TEST(GroupCommit, AnEmptyFlushSyncsOnceAfterRowsAndNeverBeforeAny) {
  Recorded r;
  const Sink sink = r.sink();
  GroupCommit writer(sink, every(64), nullptr);
  writer.flush();  // nothing written yet: nothing to sync
  EXPECT_TRUE(r.calls.empty());
  writer.take(sample(0, {0}));
  writer.flush();
  writer.flush();  // the sync of what the first flush wrote
  writer.flush();  // already synced
  ASSERT_EQ(r.calls.size(), 2u);
  EXPECT_EQ(r.calls[0], (std::vector<std::uint64_t>{0}));
  EXPECT_TRUE(r.calls[1].empty());
}

TEST(GroupCommit, CountsSamplesRunsAndFailedRunsAndSaysWhenSomeAreMissing) {
  Recorded r;
  const Sink sink = r.sink();
  GroupCommit writer(sink, every(64), nullptr);
  std::vector<io::SampleRows> got;
  got.push_back(sample(0, {0, 2, 0}));
  got.push_back(sample(1, {1, 0, 0}));
  writer.take(got);
  EXPECT_TRUE(got.empty());
  writer.flush();
  const BatchSummary s = writer.finish(3);
  EXPECT_EQ(s.samples_done, 2u);
  EXPECT_EQ(s.runs_done, 6u);
  EXPECT_EQ(s.runs_failed, 2u);
  EXPECT_TRUE(s.interrupted);
  EXPECT_FALSE(writer.finish(2).interrupted);
}

}  // namespace
}  // namespace quadmc::runner
