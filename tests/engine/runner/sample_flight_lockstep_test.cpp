// fly_sample on the lockstep path equals, bit for bit, fly_sample on the scalar path (every run
// flown alone by flight::fly) on every shipped study: every run's status, message and metric, every
// kept trajectory, at every instruction set this machine runs, and on two threads at once.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "quadmc/config/json.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/runner/sample_flight.hpp"
#include "quadmc/runner/study_runner.hpp"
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

// A shipped study as it flies (every gust, the whole manoeuvre). Under ASan and UBSan
// (scripts/test's second pass) a step costs ~35x more and those check memory and undefined
// behaviour, not values: there the flights are cut to 6 s (take-off, hover, 1 s of the manoeuvre)
// with the metric windows moved inside them, so every code path still runs, in a quarter of the
// steps. The cut goes into base_json too, which each sample's configuration is patched from.
study::Study shortened(const fs::path& file) {
  study::Study s = study::load_study(file);
#ifdef __SANITIZE_ADDRESS__
  constexpr double kDuration = 6.0;
  s.base.scenario.duration = std::min(s.base.scenario.duration, kDuration);
  s.base.scenario.maneuver_start = std::min(s.base.scenario.maneuver_start, kDuration - 1.0);
  auto& w = s.base.metrics;
  w.hover_window_start = std::min(w.hover_window_start, s.base.scenario.maneuver_start - 0.5);
  w.maneuver_skip = std::min(w.maneuver_skip, 0.5);
  s.base_json = config::to_json(s.base);
  EXPECT_EQ(study::config_for_sample(s, 0).scenario.duration, kDuration);
#endif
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

// The kernel levels this CPU runs.
std::vector<flight::Simd> levels() {
  std::vector<flight::Simd> v;
  for (const flight::Simd l : {flight::Simd::sse2, flight::Simd::avx2, flight::Simd::avx512})
    if (flight::simd_supported(l)) v.push_back(l);
  return v;
}

TEST(SampleFlightLockstep, EveryShippedStudyEqualsTheScalarPathOnEveryInstructionSet) {
  int studies = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(QUADMC_SOURCE_DIR) / "studies")) {
    if (entry.path().extension() != ".json") continue;
    const study::Study s = shortened(entry.path());
    ++studies;
    for (const std::uint64_t k : some_samples(s)) {
      const io::SampleRows scalar = fly(s, k, flight::Simd::scalar);
      for (const flight::Simd level : levels()) {
        expect_same_rows(scalar, fly(s, k, level),
                         entry.path().stem().string() + " sample " + std::to_string(k) + " " +
                             flight::simd_name(level));
      }
    }
  }
  EXPECT_GE(studies, 6);
}

// Several samples flown at once share batches (a sample of 2, 3 or 4 variants leaves lanes
// free): each sample's rows equal the scalar path's, however many samples fly together and
// at every instruction set; a sample selecting no variant, or one variant, fits in too.
TEST(SampleFlightLockstep, SeveralSamplesAtOnceEqualTheScalarPathOnEveryShippedStudy) {
  int studies = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(QUADMC_SOURCE_DIR) / "studies")) {
    if (entry.path().extension() != ".json") continue;
    const study::Study s = shortened(entry.path());
    ++studies;
    std::vector<std::uint64_t> ks;
    for (std::uint64_t k = 0; k < std::min<std::uint64_t>(s.sample_count(), 5); ++k)
      ks.push_back(s.sample_count() - 1 - k);  // the last ones, in reverse
    std::vector<SampleOptions> opts(ks.size());
    for (std::size_t j = 0; j < ks.size(); ++j) {
      opts[j].keep_trajectories = j % 2 == 0;
      opts[j].decimation = 7;
      opts[j].run_time_limit_s = 1e6;
    }
    const std::size_t V = s.variants.size();
    if (ks.size() > 2) opts[1].variants.assign(V, false);  // nothing to fly
    if (ks.size() > 3 && V > 1) {                          // one variant (and so the reference)
      opts[3].variants.assign(V, false);
      opts[3].variants[(s.reference_variant + 1) % V] = true;
    }
    std::vector<io::SampleRows> scalar;
    for (std::size_t j = 0; j < ks.size(); ++j) {
      SampleOptions o = opts[j];
      o.simd = flight::Simd::scalar;
      SampleScratch scratch;
      scalar.push_back(*fly_sample(s, ks[j], o, scratch));
    }
    for (const flight::Simd level : levels()) {
      for (auto& o : opts) o.simd = level;
      SampleScratch scratch;
      const auto rows = fly_samples(s, ks, opts, scratch);
      ASSERT_EQ(rows.size(), ks.size());
      for (std::size_t j = 0; j < ks.size(); ++j) {
        ASSERT_TRUE(rows[j].has_value());
        EXPECT_EQ(rows[j]->sample, ks[j]);
        expect_same_rows(scalar[j], *rows[j],
                         entry.path().stem().string() + " sample " + std::to_string(ks[j]) +
                             " of " + std::to_string(ks.size()) + " at once, " +
                             flight::simd_name(level));
      }
    }
  }
  EXPECT_GE(studies, 6);
}

TEST(SampleFlightLockstep, SamplesPerBatchFillWholeBatches) {
  study::Study s = shortened(fs::path(QUADMC_SOURCE_DIR) / "studies/sensitivity.json");
  ASSERT_EQ(s.variants.size(), 2u);
  EXPECT_EQ(samples_per_batch(s, flight::Simd::scalar), 1u);
  EXPECT_EQ(samples_per_batch(s, flight::Simd::sse2), 1u);  // 2 lanes, 2 variants
  const bool y = flight::simd_supported(flight::Simd::avx2);
  EXPECT_EQ(samples_per_batch(s, flight::Simd::avx2), y ? 2u : 1u);
  const bool z = flight::simd_supported(flight::Simd::avx512);  // else flown one by one
  EXPECT_EQ(samples_per_batch(s, flight::Simd::avx512), z ? 4u : 1u);
  s.variants.resize(1);
  EXPECT_EQ(samples_per_batch(s, flight::Simd::avx2), y ? 4u : 1u);
  EXPECT_EQ(samples_per_batch(s, flight::Simd::avx512), z ? 8u : 1u);
  s.base.integrator.kind = IntegratorKind::dopri5;  // flown one by one
  EXPECT_EQ(samples_per_batch(s, flight::Simd::avx512), 1u);
  const study::Study fa = shortened(fs::path(QUADMC_SOURCE_DIR) / "studies/factor-ablation.json");
  EXPECT_EQ(samples_per_batch(fa, flight::Simd::avx512), 1u);  // 16 variants fill 2 batches
  const study::Study w = shortened(fs::path(QUADMC_SOURCE_DIR) / "studies/wind-sweep.json");
  ASSERT_EQ(w.variants.size(), 3u);
  EXPECT_EQ(samples_per_batch(w, flight::Simd::avx2), y ? 4u : 1u);  // 12 runs: 3 batches
}

// The runner's grouping end to end: wind-sweep (60 samples of 3 variants, so on 4 or 8 lanes
// whole batches hold runs of several samples) through run_study on two threads equals the scalar
// path on one thread in every dataset.
TEST(SampleFlightLockstep, RunStudyWithSamplesSharingBatchesEqualsTheScalarPath) {
  const study::Study s = shortened(fs::path(QUADMC_SOURCE_DIR) / "studies/wind-sweep.json");
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "grouped";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const flight::Simd level = flight::simd_level();
  const auto run = [&](const std::string& name, flight::Simd simd, int threads) {
    RunOptions o;
    o.output = dir / name;
    o.threads = threads;
    o.progress = ProgressMode::none;
    o.simd = simd;
    const RunReport r = run_study(s, o);
    EXPECT_EQ(r.runs_done, s.sample_count() * s.variants.size());
    return io::read_results(o.output);
  };
  const io::Results scalar = run("scalar.h5", flight::Simd::scalar, 1);
  const io::Results grouped = run("grouped.h5", level, 2);
  const auto d = io::differences(scalar, grouped);
  EXPECT_TRUE(d.empty()) << ::testing::PrintToString(d);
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
