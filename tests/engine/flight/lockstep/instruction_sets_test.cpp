// Which of the lockstep kernel's instruction sets this CPU runs. The kernel and lane tests
// (lockstep_test.cpp, lane_observer_test.cpp, sample_flight_lockstep_test.cpp) cover every level
// the CPU supports; a level it lacks is reported here as a skip with its reason, so a suite run
// on a machine without AVX-512 says that the AVX-512 kernel was not tested (scripts/test lists
// the skip; CI allows it, docs/testing.md "Skips").
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "quadmc/flight/lockstep.hpp"

namespace quadmc::flight {
namespace {

class InstructionSet : public ::testing::TestWithParam<Simd> {};

TEST_P(InstructionSet, IsRunHereOrRefusedAndSkipped) {
  const Simd level = GetParam();
  if (!simd_supported(level)) {
    // A level the CPU cannot run is refused, never silently flown on another kernel.
    EXPECT_THROW(choose_simd(simd_name(level)), std::invalid_argument);
    GTEST_SKIP() << "this CPU lacks " << simd_name(level) << ": kernel_" << simd_name(level)
                 << ".cpp is built but not run by the lockstep tests here";
  }
  EXPECT_EQ(choose_simd(simd_name(level)), level);
  EXPECT_EQ(simd_lanes(level), level == Simd::sse2 ? 2 : level == Simd::avx2 ? 4 : 8);
}

INSTANTIATE_TEST_SUITE_P(Lockstep, InstructionSet,
                         ::testing::Values(Simd::sse2, Simd::avx2, Simd::avx512),
                         [](const ::testing::TestParamInfo<Simd>& p) {
                           return std::string(simd_name(p.param));
                         });

}  // namespace
}  // namespace quadmc::flight
