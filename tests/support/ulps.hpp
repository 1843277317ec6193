#pragma once
// Helpers of the accuracy tests of the model's own transcendental functions (pow_test.cpp,
// atan2_test.cpp): the error in ulps against a long double reference, and bit equality.

#include <cmath>
#include <cstring>

namespace quadmc::test {

// |r - ref| in units in the last place of the double nearest ref (subnormal ulps below 2^-1022).
inline long double ulps(double r, long double ref) {
  int e = 0;
  std::frexp(static_cast<double>(ref), &e);
  const long double ulp = std::fabs(ref) < 0x1p-1022L ? 0x1p-1074L : std::ldexp(1.0L, e - 53);
  return std::fabs(static_cast<long double>(r) - ref) / ulp;
}

// The same bits (+0 and -0 differ, a NaN equals itself).
inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace quadmc::test
