// merge_results (merge.cpp): shards of one study -> the single-machine file.
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "results_fixture.hpp"

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;
using fixture::rows_for;
using fixture::scratch;
using fixture::skeleton;

TEST(Merge, ShardsGiveTheSingleFileAndRefuseOverlapOrGap) {
  const auto single = scratch("single.h5");
  {
    auto f = PartialFile::create(scratch("single.h5.partial"), skeleton());
    std::vector<SampleRows> all;
    for (std::uint64_t k = 0; k < 5; ++k) all.push_back(rows_for(k));
    f.write(all);
    f.finalize(single);
  }
  const fs::path s0 = scratch("s0.h5"), s1 = scratch("s1.h5"), s1b = scratch("s1b.h5");
  auto shard = [&](const fs::path& out, std::vector<std::uint64_t> samples, const char* label) {
    Results sk = skeleton();
    sk.shard = label;
    auto f = PartialFile::create(fs::path(out.string() + ".partial"), sk);
    std::vector<SampleRows> rows;
    for (auto k : samples) rows.push_back(rows_for(k));
    f.write(rows);
    f.finalize(out);
  };
  shard(s0, {0, 2, 4}, "0/2");
  shard(s1, {1, 3}, "1/2");
  shard(s1b, {1}, "1/2");
  const auto merged = scratch("merged.h5");
  const fs::path ok[] = {s1, s0};  // any order
  merge_results(ok, merged);
  const Results a = read_results(single), b = read_results(merged);
  EXPECT_TRUE(differences(a, b).empty()) << ::testing::PrintToString(differences(a, b));
  EXPECT_EQ(read_trajectories(merged, 2)[0].find("t")->data,
            read_trajectories(single, 2)[0].find("t")->data);

  // An overlap is refused whichever inputs share the run, the first one too.
  for (const auto& order :
       {std::vector<fs::path>{s0, s1, s1b}, std::vector<fs::path>{s1b, s1, s0}}) {
    try {
      merge_results(order, scratch("bad1.h5"));
      ADD_FAILURE() << "an overlap must be refused";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("is in both"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(scratch("bad1.h5")));
  }
  const fs::path gap[] = {s0, s1b};
  try {
    merge_results(gap, scratch("bad2.h5"));
    FAIL() << "a gap must be refused";
  } catch (const std::runtime_error& e) {
    // Sample 3's three runs: the count, the first run's id and its sample.
    EXPECT_NE(std::string(e.what()).find("merge: 3 runs are in no input (first: run 9, sample 3)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Merge, EveryRowComesFromTheShardThatFlewIt) {
  // Shards whose rows differ from sample to sample: the merged file holds each shard's own.
  const fs::path s0 = scratch("own0.h5"), s1 = scratch("own1.h5");
  auto shard = [&](const fs::path& out, std::uint64_t parity, double offset) {
    Results sk = skeleton();
    sk.trajectory_samples.clear();
    auto f = PartialFile::create(fs::path(out.string() + ".partial"), sk);
    std::vector<SampleRows> rows;
    for (std::uint64_t k = parity; k < 5; k += 2) {
      rows.push_back(rows_for(k));
      rows.back().trajectories.clear();
      for (auto& run : rows.back().runs) run.metrics[1] += offset;
    }
    f.write(rows);
    f.finalize(out);
  };
  shard(s0, 0, 100.0);
  shard(s1, 1, 200.0);
  const auto merged = scratch("own.h5");
  const fs::path in[] = {s0, s1};
  merge_results(in, merged);
  const Results m = read_results(merged);
  EXPECT_TRUE(m.complete);
  EXPECT_TRUE(damaged_samples(m).empty());
  for (std::uint64_t k = 0; k < 5; ++k)
    for (std::uint64_t v = 0; v < 3; ++v) {
      const std::uint64_t i = k * 3 + v;
      EXPECT_EQ(m.metrics[1][i], rows_for(k).runs[v].metrics[1] + (k % 2 ? 200.0 : 100.0)) << i;
      EXPECT_EQ(m.metrics[0][i], rows_for(k).runs[v].metrics[0]) << i;
      EXPECT_EQ(m.status[i], rows_for(k).runs[v].status) << i;
      EXPECT_EQ(m.message[i], rows_for(k).runs[v].message) << i;
      EXPECT_EQ(m.done[i], 1) << i;
    }
}

TEST(Merge, RefusesAnotherStudy) {
  const fs::path a = scratch("study_a.h5"), b = scratch("study_b.h5");
  Results ra = skeleton();
  ra.done.assign(ra.run_count(), 0);
  for (int k = 0; k < 6; ++k) ra.done[k] = 1;
  for (std::uint64_t k = 0; k < 2; ++k) ra.checksum[k] = sample_checksum(ra, k);
  ra.complete = true;  // complete shard files: refused for the study, not for being partial
  write_results(a, ra);
  Results rb = skeleton();
  rb.study_sha256 = "9999";
  for (std::size_t k = 6; k < rb.run_count(); ++k) rb.done[k] = 1;
  for (std::uint64_t k = 2; k < 5; ++k) rb.checksum[k] = sample_checksum(rb, k);
  rb.complete = true;
  write_results(b, rb);
  for (const auto& order : {std::vector<fs::path>{a, b}, std::vector<fs::path>{b, a}}) {
    try {
      merge_results(order, scratch("bad3.h5"));
      ADD_FAILURE() << "another study must be refused";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("comes from another study"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace quadmc::io
