// progress.cpp: the --progress modes, how durations are printed, and the listeners told every
// update and the finish whatever the drawing mode (the Python module's progress callback and
// Ctrl-C check ride on them).
#include "quadmc/runner/progress.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <tuple>
#include <vector>

namespace quadmc::runner {
namespace {

TEST(Progress, ModesAndDurations) {
  EXPECT_EQ(parse_progress_mode("auto"), ProgressMode::automatic);
  EXPECT_EQ(parse_progress_mode("none"), ProgressMode::none);
  EXPECT_THROW(parse_progress_mode("fancy"), std::invalid_argument);
  EXPECT_EQ(Progress::format_duration(65), "1:05");
  EXPECT_EQ(Progress::format_duration(3725), "1:02:05");
  EXPECT_EQ(Progress::format_duration(-1), "--:--");
}

TEST(Progress, ListenerHearsEveryUpdateAndTheFinishEvenWhenSilent) {
  std::ostringstream out;
  Progress p(ProgressMode::none, 10, out);
  std::vector<std::tuple<std::uint64_t, std::uint64_t, std::uint64_t>> heard;
  p.listen([&](std::uint64_t d, std::uint64_t f, std::uint64_t t) { heard.emplace_back(d, f, t); });
  p.update(3, 0);
  p.update(4, 1);
  p.finish(10, 1);
  ASSERT_EQ(heard.size(), 3u);
  EXPECT_EQ(heard[0], std::make_tuple(3u, 0u, 10u));
  EXPECT_EQ(heard[2], std::make_tuple(10u, 1u, 10u));
  EXPECT_TRUE(out.str().empty());  // mode none draws nothing
}

}  // namespace
}  // namespace quadmc::runner
