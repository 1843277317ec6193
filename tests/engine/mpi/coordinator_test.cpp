// The coordinator (coordinator.cpp) on rank 0 alone (a world of one: no worker to answer, so no
// MPI call): it flies the samples through the runner's batch driver and says whether it was
// interrupted. The ranks' traffic is tested end to end under mpirun in mpirun_test.cpp.
#include "../engine/src/mpi/coordinator.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <numeric>

namespace quadmc::mpi::detail {
namespace {

// A sample of four runs whose rows are made up (what is flown is not this test's concern); the
// interrupt is raised once `stop_after` samples have been flown.
struct FakeFlights {
  std::atomic<bool> interrupt{false};
  std::uint64_t stop_after = 0;
  std::mutex m;
  std::uint64_t flown = 0;
  runner::SampleFunction fly() {
    return [this](std::uint64_t k) -> std::optional<io::SampleRows> {
      io::SampleRows s;
      s.sample = k;
      s.runs.assign(4, io::RunRow{0, 0.0, "", {static_cast<double>(k)}});
      std::lock_guard lock(m);
      if (++flown == stop_after) interrupt = true;
      return s;
    };
  }
};

runner::BatchSummary run_alone(FakeFlights& f, std::uint64_t samples, std::uint64_t& written) {
  std::vector<std::uint64_t> ids(samples);
  std::iota(ids.begin(), ids.end(), 0);
  Coordinator c(1, "sha", "unused.h5.partial", {});
  runner::BatchOptions o;
  o.threads = 1;
  o.interrupt = &f.interrupt;
  written = 0;
  return c.run(
      ids, f.fly(), [&](std::span<const io::SampleRows> rows) { written += rows.size(); }, o,
      nullptr);
}

TEST(Coordinator, AWorldOfOneFliesEverySampleAndCountsItOnce) {
  FakeFlights f;
  std::uint64_t written = 0;
  const auto s = run_alone(f, 6, written);
  EXPECT_FALSE(s.interrupted);
  EXPECT_EQ(s.samples_done, 6u);
  EXPECT_EQ(s.runs_done, 24u);
  EXPECT_EQ(s.runs_failed, 0u);
  EXPECT_EQ(written, 6u);
}

TEST(Coordinator, AnInterruptedRunSaysSoAndCountsOnlyTheSamplesFlown) {
  // Interrupted after 2 of 6 samples: their 8 runs are more than the 6 samples asked for, so a
  // count of runs taken for samples would call the run complete.
  FakeFlights f;
  f.stop_after = 2;
  std::uint64_t written = 0;
  const auto s = run_alone(f, 6, written);
  EXPECT_TRUE(s.interrupted);
  EXPECT_EQ(s.samples_done, written);
  EXPECT_LT(s.samples_done, 6u);
  EXPECT_EQ(s.runs_done, 4 * s.samples_done);
}

}  // namespace
}  // namespace quadmc::mpi::detail
