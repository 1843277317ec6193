#pragma once
// x^p for x >= 0 as exp(p log x), table-driven (Tang's method, the layout of glibc's and ARM's
// optimized-routines pow, in plain double arithmetic): the wind profile (y / y0)^p of eq (19)
// and the Dryden scale powers. One function for every path: the scalar flight and each lane of
// the lockstep kernel at every vector width compute the same IEEE operations in the same order
// (no FMA: -ffp-contract=off), so they give the same bits; std::pow could not be called in
// vector form and the same bits promised.
//
// Accuracy (tests/engine/model/pow_test.cpp): within kPowUlps of the correctly rounded x^p over
// x in [1e-12, 1e12] and |p| <= 4; exact for x = 1 or p = 0; C99's special values at 0, inf and
// NaN. x < 0 gives NaN (no caller passes one: the profile's y / y0 > 0, the Dryden 0.177 + ...).
//
//   log x = k ln2 + ln c_i + log1p(r), x = 2^k z, z in [0.707, 1.414), c_i the table's centre
//           of z's interval (128 of them), r = z / c_i - 1 in [-0.0028, 0.0040]: degree 6;
//   e^y   = 2^(m / 128) e^s, m = round(128 y / ln2), |s| <= ln2 / 256: degree 5,
//           2^(m / 128) = 2^floor(m / 128) T_(m mod 128) by adding to the exponent bits.
//
// Internal linkage on purpose (the anonymous namespace): each translation unit, and so each
// instruction set's lockstep kernel, has its own copy; a shared inline symbol built with
// AVX-512 could be picked by the linker for the baseline code.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "quadmc/model/pow_tables.hpp"

namespace quadmc::model {
namespace {  // NOLINT(cert-dcl59-cpp, google-build-namespaces): see above

namespace pow_detail {

using std::uint64_t;

// memcpy, not std::bit_cast: GCC 12 vectorises loads through the former only.
[[gnu::always_inline]] inline uint64_t bits_of(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
[[gnu::always_inline]] inline double double_of(uint64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// c ? a : b by bit masks: both sides always computed. GCC will not if-convert a ?: whose sides
// do floating-point work (it could trap, -ftrapping-math), and a loop with branches does not
// vectorise.
[[gnu::always_inline]] inline uint64_t mask_of(bool c) {
  return uint64_t{0} - static_cast<uint64_t>(c);
}
[[gnu::always_inline]] inline double pick(bool c, double a, double b) {
  const uint64_t m = mask_of(c);
  return double_of((bits_of(a) & m) | (bits_of(b) & ~m));
}

constexpr uint64_t kExponentMask = 0xfff0000000000000ULL;
constexpr double kShift = 0x1.8p52;  // t = y + kShift holds round(y) in its low mantissa bits
constexpr double kTwo52Plus2048 = 0x1p52 + 2048.0;
// |p log x| up to here: the result is normal and 2^floor(m / 128) an exponent-field add.
constexpr double kNearLimit = 704.0;

// Error-free sums and products (no FMA): a + b = s + e and a * b = p + e exactly.
struct Pair {
  double hi, lo;
};
[[gnu::always_inline]] inline Pair fast_two_sum(double a, double b) {  // |a| >= |b| or a == 0
  const double s = a + b;
  return {s, b - (s - a)};
}
[[gnu::always_inline]] inline Pair two_sum(double a, double b) {
  const double s = a + b;
  const double bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}
[[gnu::always_inline]] inline Pair split(double a) {  // Dekker: 26 + 27 bits
  const double c = 0x1.0000002p27 * a;
  const double h = c - (c - a);
  return {h, a - h};
}
[[gnu::always_inline]] inline Pair two_product(double a, double b) {
  const double p = a * b;
  const Pair x = split(a), y = split(b);
  return {p, ((x.hi * y.hi - p) + x.hi * y.lo + x.lo * y.hi) + x.lo * y.lo};
}

// ln x of a positive normal finite x, as hi + lo (to ~2^-66 relative).
[[gnu::always_inline]] inline Pair log_normal(double x) {
  using namespace pow_tables;
  const uint64_t ix = bits_of(x);
  const uint64_t tmp = ix - kOff;  // the exponent k in its top 12 bits (two's complement)
  const uint64_t i = (tmp >> 45) & 127;
  const double z = double_of(ix - (tmp & kExponentMask));
  // k as a double without an integer conversion (none in AVX2) or a branch: the top 12 bits
  // xor 0x800 are k + 2048, put in the mantissa of 2^52 and taken off again (exact).
  const double k = double_of(((tmp >> 52) ^ 0x800) | 0x4330000000000000ULL) - kTwo52Plus2048;
  // r = z / c_i - 1 with its rounding error: z * invc exactly as hi + lo, then - 1 (exact).
  const Pair zc = two_product(z, kInvC[i]);
  const double r = zc.hi - 1.0;
  // log1p(r) - r = r^2 (-1/2 + r (1/3 + r (-1/4 + r (1/5 - r / 6)))): |r|^7 / 7 < 3e-18.
  const double q =
      -0.5 + r * (0x1.5555555555555p-2 +
                  r * (-0.25 + r * (0x1.999999999999ap-3 + r * -0x1.5555555555555p-3)));
  const Pair a = fast_two_sum(k * kLn2Hi, kLogC[i]);  // k * kLn2Hi exact (kLn2Hi has 41 bits)
  const Pair b = two_sum(a.hi, r);
  return fast_two_sum(b.hi, ((k * kLn2Lo + kLogCLo[i]) + (a.lo + b.lo)) + (zc.lo + (r * r) * q));
}

// y = p ln x as hi + lo.
[[gnu::always_inline]] inline Pair times(double p, Pair lg) {
  const Pair y = two_product(p, lg.hi);
  return {y.hi, y.lo + p * lg.lo};
}

// The reduction of e^(y.hi + y.lo): m = round(128 y / ln2) in the low bits of the returned bit
// pattern, s = y - m ln2 / 128, and e^s - 1.
struct ExpParts {
  uint64_t m_bits;
  double tail;  // e^s - 1
};
[[gnu::always_inline]] inline ExpParts exp_parts(Pair y) {
  using namespace pow_tables;
  const double t = y.hi * kInvLn2N + kShift;
  const double m = t - kShift;
  // m * kLn2NHi exact (33 bits) and so is its difference with y.hi (Sterbenz).
  const double s = ((y.hi - m * kLn2NHi) - m * kLn2NLo) + y.lo;
  // e^s - 1 = s + s^2 (1/2 + s (1/6 + s (1/24 + s / 120))): |s|^6 / 720 < 6e-19.
  const double tail =
      s + (s * s) * (0.5 + s * (0x1.5555555555555p-3 +
                                s * (0x1.5555555555555p-5 + s * 0x1.1111111111111p-7)));
  return {bits_of(t), tail};
}

// e^y for |y.hi| <= kNearLimit.
[[gnu::always_inline]] inline double exp_near(Pair y) {
  const ExpParts e = exp_parts(y);
  // bits of 2^(m mod 128 / 128) plus floor(m / 128) in the exponent field (mod 2^64: negative m
  // too; the shift constant's low 51 bits are zero, so m_bits << 45 is m << 45).
  const double s =
      double_of(pow_tables::kExp2[e.m_bits & 127] + ((e.m_bits << 45) & kExponentMask));
  return s + s * e.tail;
}

// Whether the fast path does not hold for x, p (or y = p log x): x not a positive normal finite
// number, or |y| past kNearLimit (or NaN).
// Compares of doubles, & not &&: no branch and no 64-bit integer compare (none in SSE2), so
// the lanes vectorise at every width.
[[gnu::always_inline]] inline bool special(double x, double y) {
  return !((x >= 0x1p-1022) & (x <= std::numeric_limits<double>::max()) &
           (std::fabs(y) <= kNearLimit));
}

// x^p where special(x, p log x): C99's values, subnormal x, and results near over- or underflow
// (scaled by ldexp, which is exact).
[[gnu::noinline]] inline double pow_special(double x, double p) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (x == 1.0 || p == 0.0) return 1.0;
  if (std::isnan(x) || std::isnan(p) || x < 0.0) return kNaN;
  if (x == 0.0) return p > 0.0 ? 0.0 : kInf;
  if (std::isinf(x)) return p > 0.0 ? kInf : 0.0;
  if (std::isinf(p)) return (x > 1.0) == (p > 0.0) ? kInf : 0.0;
  const bool subnormal = x < 0x1p-1022;
  Pair lg = log_normal(subnormal ? x * 0x1p54 : x);
  if (subnormal) {                                              // ln x = ln(x 2^54) - 54 ln 2
    const Pair a = two_sum(lg.hi, -54.0 * pow_tables::kLn2Hi);  // the product is exact
    lg = fast_two_sum(a.hi, (a.lo + lg.lo) - 54.0 * pow_tables::kLn2Lo);
  }
  const Pair y = times(p, lg);
  if (y.hi > 709.8) return kInf;  // past ln(DBL_MAX) = 709.78...
  if (y.hi < -745.2) return 0.0;  // below ln of the least subnormal / 2 = -745.13...
  if (std::fabs(y.hi) <= kNearLimit) return exp_near(y);
  const ExpParts e = exp_parts(y);
  const double m = double_of(e.m_bits) - kShift;
  const double t = double_of(pow_tables::kExp2[e.m_bits & 127]);
  return std::ldexp(t + t * e.tail, static_cast<int>(std::floor(m / 128.0)));
}

}  // namespace pow_detail

// r[i] = x[i]^p[i] for B lanes; the same bits in every lane whatever B (each lane's operations do
// not depend on the others).
template <int B>
[[gnu::always_inline]] inline void pow_lanes(const double* __restrict x, const double* __restrict p,
                                             double* __restrict r) {
  // Only doubles and 64-bit integers in the vector loop (a flag of another width stops SSE2's
  // vectoriser); the rare lanes off the fast path are found and redone after it.
  double y_hi[B];
  for (int i = 0; i < B; ++i) {
    const pow_detail::Pair y = pow_detail::times(p[i], pow_detail::log_normal(x[i]));
    r[i] = pow_detail::exp_near(y);
    y_hi[i] = y.hi;
  }
  for (int i = 0; i < B; ++i)
    if (pow_detail::special(x[i], y_hi[i])) [[unlikely]]
      r[i] = pow_detail::pow_special(x[i], p[i]);
}

// x^p, one lane.
[[gnu::always_inline]] inline double pow(double x, double p) {
  double r;
  pow_lanes<1>(&x, &p, &r);
  return r;
}

}  // namespace
}  // namespace quadmc::model
