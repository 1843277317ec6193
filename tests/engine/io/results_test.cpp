#include "quadmc/io/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "io";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove(p);
  return p;
}

// A small study shape: 5 samples x 3 variants, one parameter, two metrics.
Results skeleton() {
  Results r;
  r.engine_version = "test";
  r.git_commit = "abc";
  r.created_utc = "2026-01-01T00:00:00Z";
  r.study_name = "unit";
  r.study_json = R"({"name":"unit"})";
  r.study_sha256 = "0123";
  r.seed = 0xfedcba9876543210ull;  // above 2^63: must survive as uint64
  r.sample_count = 5;
  r.variants = {{"simplified", {}}, {"gyro", {true}}, {"full", {true, true, true, true, false}}};
  r.reference_variant = 0;
  r.status_names = {"ok", "diverged", "tilt_exceeded", "crashed", "timeout", "error"};
  r.trajectory_samples = {2};
  r.metric_specs = {{"m_a", "m", "first"}, {"m_b", "s", "second"}};
  ParamColumn p{"vehicle.mass", "/vehicle/mass", "uniform(0.9, 1.1)", {}};
  for (std::uint64_t k = 0; k < 15; ++k)
    p.values.push_back(0.9 + 0.01 * static_cast<double>(k / 3));
  r.params.push_back(p);
  allocate_rows(r);
  return r;
}

SampleRows rows_for(std::uint64_t sample) {
  SampleRows s;
  s.sample = sample;
  for (int v = 0; v < 3; ++v) {
    RunRow r;
    r.status = (sample == 3 && v == 2) ? 1 : 0;
    r.wall_time_s = 0.001 * static_cast<double>(sample);
    r.message = r.status ? "diverged at t = 1.5 s" : "";
    r.metrics = {static_cast<double>(sample) + 0.1 * v, std::sqrt(2.0) * static_cast<double>(v)};
    s.runs.push_back(r);
  }
  if (sample == 2) {
    Trajectory t{
        "gyro",
        {true},
        {{"t", "s", 1, {0.0, 0.5, 1.0}}, {"position", "m", 3, {0, 0, 0, 0, 0.1, 0, 0, 0.2, 0}}}};
    s.trajectories.push_back(t);
  }
  return s;
}

TEST(Results, AllocatedRowsAreNotRunAndIndexedByRunId) {
  const Results r = skeleton();
  ASSERT_EQ(r.run_count(), 15u);
  for (std::uint64_t k = 0; k < 15; ++k) {
    EXPECT_EQ(r.run_id[k], k);
    EXPECT_EQ(r.sample_id[k] * 3 + r.variant_id[k], k);
    EXPECT_EQ(r.status[k], kStatusNotRun);
    EXPECT_TRUE(std::isnan(r.metrics[0][k]));
    EXPECT_EQ(r.done[k], 0);
  }
}

TEST(Results, WriteReadRoundTripIsExact) {
  Results r = skeleton();
  r.status[4] = 1;
  r.message[4] = "diverged";
  r.metrics[1][7] = 1.0 / 3.0;
  r.done.assign(r.run_count(), 1);
  r.complete = true;
  const auto p = scratch("roundtrip.h5");
  write_results(p, r);
  const Results back = read_results(p);
  EXPECT_TRUE(differences(r, back).empty()) << ::testing::PrintToString(differences(r, back));
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.created_utc, r.created_utc);
  EXPECT_TRUE(back.complete);
  EXPECT_EQ(back.variants[2].factors, r.variants[2].factors);
  EXPECT_EQ(back.params[0].pointer, "/vehicle/mass");
  EXPECT_EQ(back.metric_specs[1].units, "s");
}

TEST(Results, DifferencesNameTheDatasetAndIgnoreWallTime) {
  Results a = skeleton();
  Results b = a;
  b.wall_time_s[0] = 123.0;  // inherently non-deterministic: excluded
  b.created_utc = "other";
  EXPECT_TRUE(differences(a, b).empty());
  // One ulp in one metric is a difference.
  a.metrics[0][3] = 1.0;
  b.metrics[0][3] = std::nextafter(1.0, 2.0);
  const auto d = differences(a, b);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "metrics/m_a");
}

TEST(Results, RefusesOtherFormatsAndVersions) {
  const auto p = scratch("version.h5");
  Results r = skeleton();
  r.format_version = kFormatVersion + 1;
  write_results(p, r);
  try {
    read_results(p);
    FAIL() << "a future format version must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format_version"), std::string::npos);
  }
  const auto q = scratch("notresults.h5");
  { h5::Handle f = h5::create_file(q); }
  EXPECT_THROW(read_results(q), std::runtime_error);
}

TEST(PartialFile, BatchesLandByRunIdWhateverTheirOrder) {
  const auto pa = scratch("a.h5.partial"), pb = scratch("b.h5.partial");
  const auto fa = scratch("a.h5"), fb = scratch("b.h5");
  {
    auto a = PartialFile::create(pa, skeleton());
    const SampleRows batch1[] = {rows_for(4), rows_for(0)};
    const SampleRows batch2[] = {rows_for(2), rows_for(1), rows_for(3)};
    a.write(batch1);
    a.write(batch2);
    a.finalize(fa);
  }
  {
    auto b = PartialFile::create(pb, skeleton());
    for (std::uint64_t k = 0; k < 5; ++k) {
      const SampleRows one[] = {rows_for(k)};
      b.write(one);
    }
    b.finalize(fb);
  }
  EXPECT_FALSE(fs::exists(pa));
  EXPECT_FALSE(fs::exists(PartialFile::side_dir(pa)));
  const Results ra = read_results(fa), rb = read_results(fb);
  EXPECT_TRUE(differences(ra, rb).empty()) << ::testing::PrintToString(differences(ra, rb));
  EXPECT_EQ(ra.status[3 * 3 + 2], 1);
  EXPECT_EQ(ra.message[3 * 3 + 2], "diverged at t = 1.5 s");
  EXPECT_EQ(ra.metrics[0][4 * 3 + 1], 4.1);
  const auto traj = read_trajectories(fa, 2);
  ASSERT_EQ(traj.size(), 1u);
  EXPECT_EQ(traj[0].variant, "gyro");
  EXPECT_TRUE(traj[0].factors.gyro);
  ASSERT_NE(traj[0].find("position"), nullptr);
  EXPECT_EQ(traj[0].find("position")->width, 3u);
  EXPECT_EQ(traj[0].find("position")->data[7], 0.2);
}

TEST(PartialFile, ReopenedPartialKnowsWhatIsDone) {
  const auto p = scratch("reopen.h5.partial");
  {
    auto f = PartialFile::create(p, skeleton());
    const SampleRows batch[] = {rows_for(1), rows_for(3)};
    f.write(batch);
  }  // closed without finalising, like an interrupted run
  auto f = PartialFile::open(p);
  const auto& c = f.contents();
  EXPECT_FALSE(c.sample_done(0));
  EXPECT_TRUE(c.sample_done(1));
  EXPECT_TRUE(c.sample_done(3));
  EXPECT_EQ(c.metrics[0][3 * 3 + 1], 3.1);
  EXPECT_EQ(c.status[0], kStatusNotRun);
}

// The morris design's unit points (/design/unit_point, samples x k) survive a final file and a
// reopened partial bit for bit, count as a difference, and are absent from other files.
TEST(Results, DesignPointsRoundTripAndAreOptional) {
  Results r = skeleton();
  r.design_columns = {"vehicle.mass", "other"};
  for (std::uint64_t k = 0; k < r.sample_count; ++k)
    r.design_points.insert(r.design_points.end(), {0.125 + 0.25 * (k % 4), 1.0 / 3.0});
  r.done.assign(r.run_count(), 1);
  r.complete = true;
  const auto p = scratch("design.h5");
  write_results(p, r);
  const Results back = read_results(p);
  EXPECT_TRUE(differences(r, back).empty()) << ::testing::PrintToString(differences(r, back));
  EXPECT_EQ(back.design_columns, r.design_columns);
  const auto pp = scratch("design.h5.partial");
  { auto f = PartialFile::create(pp, r); }
  EXPECT_EQ(PartialFile::open(pp).contents().design_points, r.design_points);
  Results other = back;
  other.design_points[3] = std::nextafter(other.design_points[3], 1.0);
  EXPECT_EQ(differences(back, other), std::vector<std::string>{"design/unit_point"});
  const auto plain = scratch("plain.h5");
  write_results(plain, skeleton());
  EXPECT_TRUE(read_results(plain).design_columns.empty());
  EXPECT_TRUE(read_results(plain).design_points.empty());
}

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

  const fs::path overlap[] = {s0, s1, s1b};
  EXPECT_THROW(merge_results(overlap, scratch("bad1.h5")), std::runtime_error);
  const fs::path gap[] = {s0, s1b};
  try {
    merge_results(gap, scratch("bad2.h5"));
    FAIL() << "a gap must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("sample 3"), std::string::npos) << e.what();
  }
}

TEST(Merge, RefusesAnotherStudy) {
  const fs::path a = scratch("study_a.h5"), b = scratch("study_b.h5");
  Results ra = skeleton();
  ra.done.assign(ra.run_count(), 0);
  for (int k = 0; k < 6; ++k) ra.done[k] = 1;
  ra.complete = true;  // complete shard files: refused for the study, not for being partial
  write_results(a, ra);
  Results rb = skeleton();
  rb.study_sha256 = "9999";
  for (std::size_t k = 6; k < rb.run_count(); ++k) rb.done[k] = 1;
  rb.complete = true;
  write_results(b, rb);
  const fs::path in[] = {a, b};
  EXPECT_THROW(merge_results(in, scratch("bad3.h5")), std::runtime_error);
}

}  // namespace
}  // namespace quadmc::io
