// differences, recomputable_differences, sample_checksum and damaged_samples
// (results_compare.cpp): every determinism, resume and merge test trusts that an empty
// differences() means the two files hold the same bits, so each dataset is changed alone here and
// must be named, alone.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "results_fixture.hpp"

namespace quadmc::io {
namespace {
using fixture::rows_for;
using fixture::skeleton;

// A complete file's rows: every sample flown (rows_for) with its checksum.
Results complete() {
  Results r = skeleton();
  const std::uint64_t V = r.variants.size();
  for (std::uint64_t k = 0; k < r.sample_count; ++k) {
    const SampleRows s = rows_for(k);
    for (std::uint64_t v = 0; v < V; ++v) {
      const std::uint64_t i = k * V + v;
      r.status[i] = s.runs[v].status;
      r.wall_time_s[i] = s.runs[v].wall_time_s;
      r.message[i] = s.runs[v].message;
      for (std::size_t m = 0; m < r.metrics.size(); ++m) r.metrics[m][i] = s.runs[v].metrics[m];
      r.done[i] = 1;
    }
    r.checksum[k] = sample_checksum(r, k);
  }
  r.complete = true;
  return r;
}

struct Change {
  const char* name;  // what differences() must say
  std::function<void(Results&)> apply;
  bool recomputable;  // also named by recomputable_differences
};

TEST(ResultsCompare, EachDatasetChangedAloneIsNamedAlone) {
  const std::vector<Change> changes{
      {"format_version", [](Results& r) { r.format_version += 1; }, false},
      {"numerics_version", [](Results& r) { r.numerics_version += 1; }, false},
      {"engine_version", [](Results& r) { r.engine_version += "x"; }, false},
      {"git_commit", [](Results& r) { r.git_commit = "abd"; }, false},
      {"study_name", [](Results& r) { r.study_name = "other"; }, true},
      {"study_json", [](Results& r) { r.study_json += " "; }, true},
      {"study_sha256", [](Results& r) { r.study_sha256 = "0124"; }, true},
      {"study_warnings", [](Results& r) { r.study_warnings = "[]"; }, true},
      {"seed", [](Results& r) { r.seed ^= 1; }, true},
      {"sample_count", [](Results& r) { r.sample_count += 1; }, true},
      {"runs/variants", [](Results& r) { r.variants[2].name = "full2"; }, true},
      {"runs/variants", [](Results& r) { r.variants[1].factors.drag = true; }, true},
      {"runs/variants", [](Results& r) { r.reference_variant = 1; }, true},
      {"runs/status names", [](Results& r) { r.status_names.back() = "err"; }, true},
      {"trajectory_samples", [](Results& r) { r.trajectory_samples = {3}; }, true},
      {"runs/run_id", [](Results& r) { r.run_id[14] = 13; }, true},
      {"runs/sample_id", [](Results& r) { r.sample_id[0] = 1; }, true},
      {"runs/variant_id", [](Results& r) { r.variant_id[14] = 1; }, true},
      {"params/vehicle.mass", [](Results& r) { r.params[0].pointer = "/vehicle/massx"; }, true},
      {"params/vehicle.mass", [](Results& r) { r.params[0].describe = "fixed(1)"; }, true},
      {"params/vehicle.mass",
       [](Results& r) { r.params[0].values[14] = std::nextafter(r.params[0].values[14], 2.0); },
       true},
      {"metrics (names, units, definitions)", [](Results& r) { r.metric_specs[1].units = "ms"; },
       true},
      {"metrics (names, units, definitions)",
       [](Results& r) { r.metric_specs[0].definition = "other"; }, true},
      {"runs/status", [](Results& r) { r.status[14] = 2; }, false},
      {"runs/message", [](Results& r) { r.message[0] = "x"; }, false},
      {"runs/done", [](Results& r) { r.done[14] = 0; }, false},
      {"metrics/m_b", [](Results& r) { r.metrics[1][14] = -r.metrics[1][14]; }, false},
  };
  const Results a = complete();
  for (const auto& c : changes) {
    Results b = a;
    c.apply(b);
    const auto d = differences(a, b);
    ASSERT_EQ(d.size(), 1u) << c.name << ": " << ::testing::PrintToString(d);
    EXPECT_EQ(d[0], c.name);
    EXPECT_EQ(differences(b, a), d) << c.name << ": not symmetric";
    const auto r = recomputable_differences(a, b);
    EXPECT_EQ(r.size(), c.recomputable ? 1u : 0u) << c.name << ": " << ::testing::PrintToString(r);
  }
}

TEST(ResultsCompare, MetricsAreComparedBitForBitInEveryRow) {
  const Results a = complete();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t m = 0; m < a.metrics.size(); ++m)
    for (std::uint64_t k = 0; k < a.run_count(); ++k) {
      Results b = a;
      b.metrics[m][k] = std::nextafter(a.metrics[m][k], 1e9);
      EXPECT_EQ(differences(a, b), std::vector<std::string>{"metrics/" + a.metric_specs[m].name})
          << m << " " << k;
    }
  // +0 and -0 compare equal as numbers, not as bits; NaN and NaN are the same bits.
  Results zero = a, minus_zero = a;
  zero.metrics[0][0] = 0.0;
  minus_zero.metrics[0][0] = -0.0;
  EXPECT_EQ(differences(zero, minus_zero).size(), 1u);
  Results n1 = a, n2 = a;
  n1.metrics[1][3] = n2.metrics[1][3] = nan;
  EXPECT_TRUE(differences(n1, n2).empty());
  EXPECT_TRUE(differences(a, a).empty());
}

TEST(ResultsCompare, WallTimeCreationTimeAndShardAreNotCompared) {
  const Results a = complete();
  Results b = a;
  b.wall_time_s[5] = 99.0;
  b.created_utc = "2030-01-01T00:00:00Z";
  b.shard = "1/2";
  b.checksum[1] = 7;
  EXPECT_TRUE(differences(a, b).empty()) << ::testing::PrintToString(differences(a, b));
}

TEST(ResultsCompare, TheChecksumCoversEveryPartOfASamplesRowsAndOnlyThem) {
  const Results a = complete();
  const std::uint64_t V = a.variants.size();
  for (std::uint64_t k = 0; k < a.sample_count; ++k) {
    EXPECT_EQ(a.checksum[k], sample_checksum(rows_for(k))) << k;
    EXPECT_NE(a.checksum[k], 0u);
  }
  const std::vector<std::function<void(Results&, std::uint64_t)>> edits{
      [](Results& r, std::uint64_t i) { r.status[i] += 1; },
      [](Results& r, std::uint64_t i) { r.wall_time_s[i] += 1e-9; },
      [](Results& r, std::uint64_t i) { r.message[i] += "!"; },
      [](Results& r, std::uint64_t i) { r.metrics[0][i] = std::nextafter(r.metrics[0][i], 1e9); },
      [](Results& r, std::uint64_t i) { r.metrics[1][i] = std::nextafter(r.metrics[1][i], 1e9); },
  };
  for (std::uint64_t v = 0; v < V; ++v)  // every run of sample 2, the first, the middle, the last
    for (std::size_t e = 0; e < edits.size(); ++e) {
      Results b = a;
      edits[e](b, 2 * V + v);
      EXPECT_NE(sample_checksum(b, 2), a.checksum[2]) << "run " << v << " edit " << e;
      EXPECT_EQ(sample_checksum(b, 1), a.checksum[1]);
      EXPECT_EQ(sample_checksum(b, 3), a.checksum[3]);
      EXPECT_EQ(damaged_samples(b), std::vector<std::uint64_t>{2}) << "run " << v << " edit " << e;
    }
  // A message is stored cut at its first kMessageLength bytes: what lies beyond is not hashed.
  Results longer = a, longest = a;
  longer.message[0] = std::string(kMessageLength, 'a');
  longest.message[0] = std::string(kMessageLength, 'a') + "tail";
  EXPECT_EQ(sample_checksum(longer, 0), sample_checksum(longest, 0));
}

TEST(ResultsCompare, DamagedSamplesAreThoseWithMixedFlagsOrAWrongSum) {
  Results r = complete();
  EXPECT_TRUE(damaged_samples(r).empty());
  r.done[0 * 3 + 1] = 0;  // sample 0: one run of three marked undone
  r.done[4 * 3 + 0] = 2;  // sample 4: a flag that is neither 0 nor 1
  r.checksum[2] ^= 1;     // sample 2: the stored sum is off
  EXPECT_EQ(damaged_samples(r), (std::vector<std::uint64_t>{0, 2, 4}));
  // A sample no run of which is done is not damaged, whatever its sum; a version 1 file has no
  // sums to check.
  Results fresh = skeleton();
  fresh.checksum.assign(fresh.sample_count, 0);
  EXPECT_TRUE(damaged_samples(fresh).empty());
  r.format_version = 1;
  EXPECT_TRUE(damaged_samples(r).empty());
}

}  // namespace
}  // namespace quadmc::io
