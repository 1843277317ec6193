// PartialFile (partial.cpp): batches in any order, reopening, finalizing.
#include <gtest/gtest.h>

#include <filesystem>

#include "results_fixture.hpp"

namespace quadmc::io {
namespace {
namespace fs = std::filesystem;
using fixture::rows_for;
using fixture::scratch;
using fixture::skeleton;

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

}  // namespace
}  // namespace quadmc::io
