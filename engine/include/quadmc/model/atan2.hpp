#pragma once
// atan2(y, x) in plain double arithmetic, table-driven, and from it the Euler angles of a
// rotation (euler_from_rotation, rotation.cpp; asin v = atan2(v, sqrt(1 - v^2))). One
// function for every path, as model::pow (pow.hpp): the scalar flight and each lane of the
// lockstep kernel at every vector width compute the same IEEE operations in the same order (no
// FMA), so they give the same bits; glibc's atan2 and asin could not be called in vector form
// and the same bits promised.
//
// Accuracy (tests/engine/model/atan2_test.cpp): within kAtan2Ulps of the correctly rounded
// value for finite arguments; C99's special values (signed zeros, infinities, NaN) as glibc's
// atan2 gives them, which is called for them alone.
//
//   t = min(|x|, |y|) / max(|x|, |y|) in [0, 1] as a double-double, c = round(64 t) / 64 (0 for
//   t < 1/16), u = (t - c) / (1 + t c) as a double-double (t - c exact; |u| <= 1/128, or < 1/16
//   where c = 0): atan t = atan c + atan u, atan c from the table as head + tail, atan u the
//   series to u^15; then pi/2 - (.) where |y| > |x| and pi - (.) where x < 0, in double-double,
//   and the sign of y. glibc's atan2 for the special values and for operands past 2^996, where
//   the exact products would overflow.
//
// Internal linkage on purpose, as pow.hpp (each instruction set's kernel has its own copy).

#include <cmath>
#include <cstdint>

#include "quadmc/model/atan_tables.hpp"
#include "quadmc/model/pow.hpp"  // pow_detail: bits, double-double sums and products

namespace quadmc::model {
namespace {  // NOLINT(cert-dcl59-cpp, google-build-namespaces): see above

namespace atan2_detail {

using pow_detail::bits_of;
using pow_detail::double_of;
using pow_detail::fast_two_sum;
using pow_detail::mask_of;
using pow_detail::Pair;
using pow_detail::pick;
using pow_detail::two_sum;

constexpr std::uint64_t kSign = 0x8000000000000000ULL;
constexpr double kShift = 0x1.8p52;  // t 64 + kShift holds round(64 t) in its low mantissa bits

// a - b for a double-double b below a: the head of (hi + lo) - (b.hi + b.lo).
[[gnu::always_inline]] inline Pair minus(double hi, double lo, Pair b) {
  const Pair s = two_sum(hi, -b.hi);
  return fast_two_sum(s.hi, s.lo + (lo - b.lo));
}

// atan2(y, x) where the quotient's tail `t_lo` comes out finite, |t_lo| <= 1 (not both operands
// zero or infinite, no NaN, no operand so large that the exact product overflows). Selects, not
// branches, and only doubles and 64-bit integers (a bool output stops the vectoriser), so the
// lanes vectorise.
[[gnu::always_inline]] inline double atan2_fast(double y, double x, double& t_lo) {
  using namespace atan_tables;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool swap = ay > ax;
  const double num = pick(swap, ax, ay), den = pick(swap, ay, ax);
  // t = num / den as hi + lo: the exact remainder num - hi den (Sterbenz), divided.
  const double t = num / den;
  const Pair td = pow_detail::two_product(t, den);
  t_lo = ((num - td.hi) - td.lo) / den;
  // c = round(64 t) / 64, or 0 below 1/16 (where the series alone is accurate).
  const double m = t * kN + kShift;
  const bool near_zero = t < 1.0 / 16.0;
  const double c = pick(near_zero, 0.0, (m - kShift) * (1.0 / kN));
  const std::uint64_t i = bits_of(m) & 127 & ~mask_of(near_zero);
  // u = (t - c) / (1 + t c) as hi + lo (t - c exact; exactly t's pair where c = 0).
  const double d = 1.0 + t * c;
  const double n = t - c;
  const double u = n / d;
  const Pair ud = pow_detail::two_product(u, d);
  const double u_lo = (((n - ud.hi) - ud.lo) + t_lo) / d;
  // atan u - u = u z P(z), z = u^2, |u| <= 1/16: the series to u^15 (|u|^17 / 17 < 2^-72).
  const double z = u * u;
  const double p =
      u * (z * (-0x1.5555555555555p-2 +
                z * (0x1.999999999999ap-3 +
                     z * (-0x1.2492492492492p-3 +
                          z * (0x1.c71c71c71c71cp-4 +
                               z * (-0x1.745d1745d1746p-4 +
                                    z * (0x1.3b13b13b13b14p-4 + z * -0x1.1111111111111p-4)))))));
  // atan c + u + (atan c's tail + u_lo + p): kAtanHi[i] >= 8 |u| where it is not 0.
  const Pair h = fast_two_sum(kAtanHi[i], u);
  Pair r = fast_two_sum(h.hi, h.lo + (kAtanLo[i] + (u_lo + p)));
  const Pair q = minus(kHalfPiHi, kHalfPiLo, r);
  r = {pick(swap, q.hi, r.hi), pick(swap, q.lo, r.lo)};
  const Pair w = minus(kPiHi, kPiLo, r);
  const double a = pick(x < 0.0, w.hi, r.hi);
  return double_of((bits_of(a) & ~kSign) | (bits_of(y) & kSign));
}

}  // namespace atan2_detail

// r[i] = atan2(y[i], x[i]) for B lanes; the same bits in every lane whatever B.
template <int B>
[[gnu::always_inline]] inline void atan2_lanes(const double* __restrict y,
                                               const double* __restrict x, double* __restrict r) {
  double t_lo[B];
  for (int i = 0; i < B; ++i) r[i] = atan2_detail::atan2_fast(y[i], x[i], t_lo[i]);
  for (int i = 0; i < B; ++i)
    if (!(std::fabs(t_lo[i]) <= 1.0)) [[unlikely]]
      r[i] = std::atan2(y[i], x[i]);  // C99's special values, and operands past 2^996
}

// The Euler angles of B rotations from the five entries they need (R(i, j) as rij [B]):
// theta = asin(clamp(R10, -1, 1)) as atan2(v, sqrt(1 - v^2)), gamma = atan2(-R12, R11),
// psi = atan2(-R20, R00) (model::euler_from_rotation).
template <int B>
[[gnu::always_inline]] inline void euler_lanes(const double* r10, const double* r12,
                                               const double* r11, const double* r20,
                                               const double* r00, double* gamma, double* theta,
                                               double* psi) {
  double v[B], cv[B], y[B], y2[B];
  for (int i = 0; i < B; ++i) {
    v[i] = atan2_detail::pick(r10[i] < -1.0, -1.0,
                              atan2_detail::pick(1.0 < r10[i], 1.0, r10[i]));  // std::clamp
    // 1 - v^2: directly where v^2 < 1/4 (one rounding near 1), else (1 - v)(1 + v) (1 - v exact).
    const double w =
        atan2_detail::pick(std::fabs(v[i]) < 0.5, 1.0 - v[i] * v[i], (1.0 - v[i]) * (1.0 + v[i]));
    cv[i] = std::sqrt(w);
    y[i] = -r12[i];
    y2[i] = -r20[i];
  }
  atan2_lanes<B>(v, cv, theta);
  atan2_lanes<B>(y, r11, gamma);
  atan2_lanes<B>(y2, r00, psi);
}

}  // namespace
}  // namespace quadmc::model
