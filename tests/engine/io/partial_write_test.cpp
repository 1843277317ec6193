// PartialFile::write's shortcuts keep the file what the plain writer would make it: a checksum
// computed where the sample was flown equals the writer's own, messages it skips writing (empty
// rows over the NUL fill) are never stale on disk, and a wrong checksum is caught, not trusted.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "quadmc/io/results.hpp"

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;

constexpr std::uint64_t kSamples = 6;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "io-partial";
  fs::create_directories(dir);
  fs::remove(dir / name);
  fs::remove(dir / (name + ".partial"));
  fs::remove_all(dir / (name + ".partial.d"));
  return dir / name;
}

Results skeleton() {
  Results r;
  r.engine_version = "test";
  r.git_commit = "test";
  r.study_json = R"({"name": "partial-write"})";
  r.study_sha256 = "0123";
  r.sample_count = kSamples;
  r.variants = {{"simplified", {}}, {"gyro", {true}}};
  r.status_names = {"ok", "diverged"};
  r.metric_specs = {{"a", "1", "a"}, {"b", "1", "b"}};
  allocate_rows(r);
  return r;
}

SampleRows rows(std::uint64_t k, const std::string& message) {
  SampleRows s;
  s.sample = k;
  for (int v = 0; v < 2; ++v)
    s.runs.push_back({message.empty() ? 0 : 1, 0.25 * k + v, message, {1.0 * k, -0.5 * v}});
  return s;
}

TEST(PartialWrite, ChecksumOfTheRowsEqualsTheWritersOwn) {
  const fs::path partial = scratch("sum.h5").string() + ".partial";
  auto file = PartialFile::create(partial, skeleton());
  // A message over the stored 256 bytes: both hash it cut as stored.
  std::vector<SampleRows> batch{rows(1, std::string(300, 'm')), rows(2, ""), rows(4, "tilt")};
  std::vector<std::uint64_t> flown;
  for (auto& s : batch) flown.push_back(sample_checksum(s));
  file.write(batch);  // checksum 0: the writer hashes what it stored
  for (std::size_t i = 0; i < batch.size(); ++i) {
    EXPECT_EQ(file.contents().checksum[batch[i].sample], flown[i]) << batch[i].sample;
    EXPECT_EQ(sample_checksum(file.contents(), batch[i].sample), flown[i]) << batch[i].sample;
  }
}

TEST(PartialWrite, SkippedEmptyMessagesAreNeverStaleOnDisk) {
  const fs::path out = scratch("messages.h5");
  const fs::path partial = out.string() + ".partial";
  {
    auto file = PartialFile::create(partial, skeleton());
    std::vector<SampleRows> first{rows(0, "diverged: first try"), rows(1, ""), rows(2, "x")};
    file.write(first);
    // Sample 2 again in the same run, now without a message: the old one must not stay.
    std::vector<SampleRows> again{rows(2, "")};
    again[0].checksum = sample_checksum(again[0]);
    file.write(again);
    file.close();
  }
  {
    // Reopened (as --resume does): sample 0 written again without a message.
    auto file = PartialFile::open(partial);
    std::vector<SampleRows> rest{rows(0, ""), rows(3, ""), rows(4, ""), rows(5, "")};
    for (auto& s : rest) s.checksum = sample_checksum(s);
    file.write(rest);
    file.finalize(out);
  }
  const Results r = read_results(out);
  for (std::uint64_t i = 0; i < r.run_count(); ++i) {
    EXPECT_EQ(r.message[i], "") << "run " << i;
    EXPECT_EQ(r.status[i], 0) << "run " << i;
  }
  EXPECT_TRUE(damaged_samples(r).empty());
}

TEST(PartialWrite, AWrongChecksumFromTheFlyingSideIsFoundAtFinalize) {
  const fs::path out = scratch("wrong.h5");
  auto file = PartialFile::create(fs::path(out.string() + ".partial"), skeleton());
  std::vector<SampleRows> all;
  for (std::uint64_t k = 0; k < kSamples; ++k) {
    all.push_back(rows(k, ""));
    all.back().checksum = sample_checksum(all.back());
  }
  all[3].checksum ^= 1;  // what a rank that hashed other bits would send
  file.write(all);
  EXPECT_THROW(file.finalize(out), std::runtime_error);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace quadmc::io
