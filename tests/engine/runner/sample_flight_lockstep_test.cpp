// fly_sample on the lockstep path equals, bit for bit, fly_sample on the scalar path (every run
// flown alone by flight::fly) on every shipped study: every run's status, message and metric, every
// kept trajectory, at every instruction set this machine runs, and on two threads at once.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "quadmc/flight/lockstep.hpp"
#include "quadmc/runner/sample_flight.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::runner {
namespace {

namespace fs = std::filesystem;

bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_same_rows(const io::SampleRows& a, const io::SampleRows& b, const std::string& where) {
  ASSERT_EQ(a.runs.size(), b.runs.size()) << where;
  for (std::size_t v = 0; v < a.runs.size(); ++v) {
    const std::string w = where + ", variant " + std::to_string(v);
    EXPECT_EQ(a.runs[v].status, b.runs[v].status) << w;
    EXPECT_EQ(a.runs[v].message, b.runs[v].message) << w;
    ASSERT_EQ(a.runs[v].metrics.size(), b.runs[v].metrics.size()) << w;
    for (std::size_t m = 0; m < a.runs[v].metrics.size(); ++m)
      EXPECT_TRUE(same(a.runs[v].metrics[m], b.runs[v].metrics[m]))
          << w << ", metric " << metric_specs()[m].name << ": " << a.runs[v].metrics[m] << " vs "
          << b.runs[v].metrics[m];
  }
  ASSERT_EQ(a.trajectories.size(), b.trajectories.size()) << where;
  for (std::size_t i = 0; i < a.trajectories.size(); ++i) {
    const auto& ta = a.trajectories[i];
    const auto& tb = b.trajectories[i];
    EXPECT_EQ(ta.variant, tb.variant) << where;
    ASSERT_EQ(ta.signals.size(), tb.signals.size()) << where;
    for (std::size_t k = 0; k < ta.signals.size(); ++k) {
      const auto& da = ta.signals[k].data;
      const auto& db = tb.signals[k].data;
      ASSERT_EQ(da.size(), db.size()) << where << ", " << ta.variant << " " << ta.signals[k].name;
      EXPECT_EQ(std::memcmp(da.data(), db.data(), da.size() * sizeof(double)), 0)
          << where << ", " << ta.variant << " " << ta.signals[k].name;
    }
  }
}

// A shipped study shortened to 6 s (1 s of the manoeuvre) so the test stays short.
study::Study shortened(const fs::path& file) {
  study::Study s = study::load_study(file);
  s.base.scenario.duration = std::min(s.base.scenario.duration, 6.0);
  s.base.scenario.maneuver_start = std::min(s.base.scenario.maneuver_start, 5.0);
  return s;
}

std::vector<std::uint64_t> some_samples(const study::Study& s) {
  const std::uint64_t n = s.sample_count();
  std::vector<std::uint64_t> k{0};
  if (n > 2) k.push_back(n / 2);
  if (n > 1) k.push_back(n - 1);
  return k;
}

io::SampleRows fly(const study::Study& s, std::uint64_t k, flight::Simd simd) {
  SampleOptions o;
  o.keep_trajectories = true;
  o.decimation = 7;
  o.run_time_limit_s = 1e6;
  o.simd = simd;
  SampleScratch scratch;
  auto rows = fly_sample(s, k, o, scratch);
  EXPECT_TRUE(rows.has_value());
  return rows ? *rows : io::SampleRows{};
}

TEST(SampleFlightLockstep, EveryShippedStudyEqualsTheScalarPathOnEveryInstructionSet) {
  int studies = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(QUADMC_SOURCE_DIR) / "studies")) {
    if (entry.path().extension() != ".json") continue;
    const study::Study s = shortened(entry.path());
    ++studies;
    for (const std::uint64_t k : some_samples(s)) {
      const io::SampleRows scalar = fly(s, k, flight::Simd::scalar);
      for (const flight::Simd level :
           {flight::Simd::sse2, flight::Simd::avx2, flight::Simd::avx512}) {
        if (!flight::simd_supported(level)) continue;
        expect_same_rows(scalar, fly(s, k, level),
                         entry.path().stem().string() + " sample " + std::to_string(k) + " " +
                             flight::simd_name(level));
      }
    }
  }
  EXPECT_GE(studies, 6);
}

TEST(SampleFlightLockstep, TwoThreadsGiveWhatOneGives) {
  const study::Study s = shortened(fs::path(QUADMC_SOURCE_DIR) / "studies/factor-ablation.json");
  const std::vector<std::uint64_t> samples{3, 4};
  std::vector<io::SampleRows> one, two(samples.size());
  for (const auto k : samples) one.push_back(fly(s, k, flight::simd_level()));
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < 2; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = t; i < samples.size(); i += 2)
        two[i] = fly(s, samples[i], flight::simd_level());
    });
  for (auto& th : threads) th.join();
  for (std::size_t i = 0; i < samples.size(); ++i)
    expect_same_rows(one[i], two[i], "sample " + std::to_string(samples[i]));
}

}  // namespace
}  // namespace quadmc::runner
