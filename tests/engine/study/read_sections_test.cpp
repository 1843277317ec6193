// Checked counts, names that are safe as HDF5 link names, and time limits the runner can count:
// each rejected up front with the study-file pointer.
#include <gtest/gtest.h>

#include <string>

#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

using nlohmann::json;

std::vector<Issue> issues_of(const json& j) {
  try {
    (void)parse_study(j);
  } catch (const ValidationError& e) {
    return e.issues;
  }
  return {};
}

bool mentions(const std::vector<Issue>& issues, const std::string& pointer,
              const std::string& text = "") {
  for (const auto& i : issues)
    if (i.pointer == pointer && i.message.find(text) != std::string::npos) return true;
  return false;
}

json grid(const std::string& pointer, double lo, double hi, int count) {
  return {{"pointer", pointer}, {"grid", {{"start", lo}, {"stop", hi}, {"count", count}}}};
}

// 3000^3 grid points x (2^31 - 5) rows does not fit in 64 bits: it used to wrap (16 samples
// flown for 2.2e18 x 2.1e9); now it is an error naming the counts, even with allow_large.
TEST(StudyCounts, SamplesTimesRowsThatOverflowAreAnError) {
  const json j{{"name", "o"},
               {"parameters",
                {grid("/vehicle/mass", 1, 1.5, 3000), grid("/vehicle/arm_length", 0.2, 0.3, 3000),
                 grid("/vehicle/body_radius", 0.2, 0.3, 3000)}},
               {"sampling", {{"samples", 2147483643}, {"allow_large", true}}}};
  const auto is = issues_of(j);
  ASSERT_EQ(is.size(), 1u) << format_issues(is);
  EXPECT_TRUE(mentions(is, "/sampling/samples", "27000000000 grid point(s) x 2147483643"));
  EXPECT_TRUE(mentions(is, "/sampling/samples", "64-bit"));
}

// The same grid with 2^21 rows fits in 64 bits but is far above the limit: the limit message, with
// the exact count (not a wrapped one).
TEST(StudyCounts, LargeButRepresentableCountsAreReportedExactly) {
  const json j{{"name", "o"},
               {"parameters",
                {grid("/vehicle/mass", 1, 1.5, 3000), grid("/vehicle/arm_length", 0.2, 0.3, 3000)}},
               {"sampling", {{"samples", 2097152}}},
               {"factors", {{"full_factorial", {"gyro", "drag"}}}}};
  const auto is = issues_of(j);
  EXPECT_TRUE(mentions(is, "/sampling/samples", "found 75497472000000 runs (18874368000000"))
      << format_issues(is);
}

TEST(StudyNames, ParameterAndVariantNamesMustBeUsableAsHdf5Names) {
  const std::string long_name(64, 'x'), ok_name(63, 'y');
  json variants = json::object();
  variants["simplified"] = json::object();
  variants["g/w"] = {{"gyro", true}};
  variants[long_name] = {{"wind", true}};
  json params = json::array();
  params.push_back({{"name", "a/b"}, {"pointer", "/vehicle/mass"}, {"grid", {1.0, 1.1}}});
  params.push_back({{"name", long_name}, {"pointer", "/vehicle/arm_length"}, {"grid", {0.2}}});
  params.push_back({{"name", "."}, {"pointer", "/vehicle/body_radius"}, {"grid", {0.3}}});
  params.push_back({{"name", "tab\there"}, {"pointer", "/vehicle/body_height"}, {"grid", {0.1}}});
  params.push_back({{"name", ok_name}, {"pointer", "/wind/direction"}, {"grid", {0.0}}});
  json j = {{"name", "n"}, {"parameters", params}};
  j["factors"]["variants"] = variants;
  const auto is = issues_of(j);
  EXPECT_TRUE(mentions(is, "/parameters/0/name", "without '/'")) << format_issues(is);
  EXPECT_TRUE(mentions(is, "/parameters/1/name", "at most 63 bytes (it has 64)"));
  EXPECT_TRUE(mentions(is, "/parameters/2/name", "other than"));
  EXPECT_TRUE(mentions(is, "/parameters/3/name", "control characters"));
  EXPECT_FALSE(mentions(is, "/parameters/4/name"));
  EXPECT_TRUE(mentions(is, "/factors/variants/g~1w", "without '/'"));
  EXPECT_TRUE(mentions(is, "/factors/variants/" + long_name, "at most 63 bytes"));
  EXPECT_EQ(is.size(), 6u) << format_issues(is);
}

// run_time_limit_s is counted in nanoseconds by the runner: 1e10 s used to overflow and mark
// every run `timeout`.
TEST(StudyLimits, RunTimeLimitMustFitTheRunnersClock) {
  EXPECT_TRUE(mentions(issues_of({{"name", "t"}, {"outputs", {{"run_time_limit_s", 1e10}}}}),
                       "/outputs/run_time_limit_s", "at most 1e9"));
  EXPECT_TRUE(issues_of({{"name", "t"}, {"outputs", {{"run_time_limit_s", 1e9}}}}).empty());
}

// Base errors and parameter-range errors come in one pass: a parameter value is blamed only for
// the issues it adds to the base's own.
TEST(StudyLimits, BaseAndParameterErrorsComeInOnePass) {
  const json j{{"name", "p"},
               {"base", {{"vehicle", {{"arm_length", -1.0}}}}},
               {"parameters",
                {{{"pointer", "/vehicle/mass"}, {"grid", {1.0, -2.0}}},
                 {{"pointer", "/vehicle/inertia/Izz"}, {"grid", {0.1, 0.2}}}}}};
  const auto is = issues_of(j);
  EXPECT_TRUE(mentions(is, "/base/vehicle/arm_length", "expected a finite number > 0"))
      << format_issues(is);
  EXPECT_TRUE(mentions(is, "/parameters/0/grid/1", "/vehicle/mass"));
  EXPECT_FALSE(mentions(is, "/parameters/1/grid/0"));
  EXPECT_FALSE(mentions(is, "/parameters/1/grid/1"));
  EXPECT_EQ(is.size(), 2u) << format_issues(is);
}

}  // namespace
}  // namespace quadmc::study
