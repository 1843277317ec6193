// progress.cpp: the --progress modes and how durations are printed.
#include "quadmc/runner/progress.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace quadmc::runner
