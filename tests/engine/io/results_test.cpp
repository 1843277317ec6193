#include "quadmc/io/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "results_fixture.hpp"

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;
using fixture::scratch;
using fixture::skeleton;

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

}  // namespace
}  // namespace quadmc::io
