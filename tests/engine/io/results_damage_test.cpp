// Crafted and damaged results files: every dataset's shape is checked,
// so a file whose columns disagree gives a message naming the dataset -- never a read past the
// end, a bare vector::_M_range_check or a crash. And the partial file's checksums and recomputed
// columns find damage.
#include <gtest/gtest.h>

#include <filesystem>

#include "quadmc/io/h5.hpp"
#include "quadmc/io/results.hpp"

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "io-damage";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  fs::remove_all(p);
  fs::remove_all(p.string() + ".d");
  return p;
}

Results skeleton() {
  Results r;
  r.engine_version = "test";
  r.git_commit = "abc";
  r.created_utc = "2026-01-01T00:00:00Z";
  r.study_name = "unit";
  r.study_json = R"({"name":"unit"})";
  r.study_sha256 = "0123";
  r.sample_count = 5;
  r.variants = {{"simplified", {}}, {"gyro", {true}}, {"full", {true, true, true, true, false}}};
  r.status_names = {"ok", "diverged"};
  r.metric_specs = {{"m_a", "m", "first"}};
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
  for (int v = 0; v < 3; ++v) s.runs.push_back({0, 0.01, "", {static_cast<double>(sample) + v}});
  return s;
}

std::string read_error(const fs::path& p) {
  try {
    (void)read_results(p);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Replaces dataset `path` of file `p` by a uint8/uint64 column of `rows` rows.
template <class T>
void replace_column(const fs::path& p, const std::string& path, std::uint64_t rows) {
  h5::Handle f = h5::open_file(p, true);
  ASSERT_GE(H5Ldelete(f, path.c_str(), H5P_DEFAULT), 0);
  const std::vector<T> v(rows, 1);
  h5::write_vector<T>(f, path, std::span<const T>(v), h5::Storage{true, 0});
  f.close(p.string());
}

TEST(Damage, ADoneColumnShorterThanTheRunsIsNamed) {
  const auto p = scratch("short_done.h5");
  write_results(p, skeleton());
  replace_column<std::uint8_t>(p, "runs/done", 12);
  const auto e = read_error(p);
  EXPECT_NE(e.find("done has 12 rows, expected 15"), std::string::npos) << e;
}

TEST(Damage, AChecksumColumnOfTheWrongLengthIsNamed) {
  const auto p = scratch("short_sum.h5");
  write_results(p, skeleton());
  replace_column<std::uint64_t>(p, "runs/checksum", 2);
  const auto e = read_error(p);
  EXPECT_NE(e.find("checksum has 2 rows, expected 5"), std::string::npos) << e;
}

TEST(Damage, AVariantTableOfTheWrongLengthIsNamed) {
  const auto p = scratch("variants.h5");
  Results r = skeleton();
  write_results(p, r);
  {
    h5::Handle f = h5::open_file(p, true);
    h5::set_attr_u64(f, "variant_count", 4);
    f.close(p.string());
  }
  const auto e = read_error(p);
  EXPECT_NE(e.find("runs/variants has shape (3), expected (4)"), std::string::npos) << e;
}

TEST(Damage, AVersion1FileReadsAsNumericsVersion1) {
  const auto p = scratch("v1.h5");
  Results r = skeleton();
  r.format_version = 1;
  write_results(p, r);
  {
    h5::Handle f = h5::open_file(p, true);
    ASSERT_GE(H5Adelete(f, "numerics_version"), 0);
    f.close(p.string());
  }
  const Results back = read_results(p);
  EXPECT_EQ(back.numerics_version, 1);
  EXPECT_TRUE(back.checksum.empty());
  EXPECT_TRUE(damaged_samples(back).empty());
}

TEST(Damage, ResumeRefliesSamplesFailingTheirChecksumAndRepairsStudyColumns) {
  const auto p = scratch("r.h5.partial");
  const Results expected = skeleton();
  {
    auto f = PartialFile::create(p, expected);
    const SampleRows batch[] = {rows_for(0), rows_for(1), rows_for(3)};
    f.write(batch);
  }
  {  // one metric of sample 1 and one parameter value change on disk
    h5::Handle f = h5::open_file(p, true);
    {
      h5::Handle m = h5::open_dataset(f, "metrics/m_a");
      const double v = 42.0;
      h5::write_rows(m, H5T_NATIVE_DOUBLE, 1 * 3 + 2, 1, 1, &v);
      h5::Handle q = h5::open_dataset(f, "params/vehicle.mass");
      h5::write_rows(q, H5T_NATIVE_DOUBLE, 7, 1, 1, &v);
    }
    f.close(p.string());
  }
  EXPECT_EQ(damaged_samples(read_results(p)), std::vector<std::uint64_t>{1});
  auto f = PartialFile::open(p, &expected);
  EXPECT_EQ(f.refly(), std::vector<std::uint64_t>{1});
  EXPECT_EQ(f.repaired(), std::vector<std::string>{"params/vehicle.mass"});
  EXPECT_TRUE(f.contents().sample_done(0));
  EXPECT_FALSE(f.contents().sample_done(1));
  EXPECT_TRUE(f.contents().sample_done(3));
  EXPECT_EQ(f.contents().params[0].values[7], expected.params[0].values[7]);
  // Flown again, the final file is whole and right.
  const SampleRows rest[] = {rows_for(1), rows_for(2), rows_for(4)};
  f.write(rest);
  const auto out = scratch("r.h5");
  f.finalize(out);
  const Results r = read_results(out);
  EXPECT_TRUE(damaged_samples(r).empty());
  EXPECT_EQ(r.metrics[0][1 * 3 + 2], 3.0);
  EXPECT_EQ(r.params[0].values[7], expected.params[0].values[7]);
}

}  // namespace
}  // namespace quadmc::io
