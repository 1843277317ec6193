#pragma once
// e^x and e^x - 1 in plain double arithmetic: the Dryden filter's transition and noise gains
// (turbulence.cpp's step: e^(-dt / tau) and sqrt(-(e^(-2 dt / tau) - 1)), three per step and run).
// One function for every path, as model::pow (pow.hpp): the scalar flight and each lane of the
// lockstep kernel at every vector width compute the same IEEE operations in the same order (no
// FMA), so they give the same bits; glibc's exp and expm1, called lane by lane, were 5-8 % of a
// turbulent study (perf).
//
// Accuracy (tests/engine/model/exp_test.cpp): exp within kExpUlps of the correctly rounded value
// for |x| <= 704, expm1 within kExpm1Ulps; C99's special values (glibc's exp and expm1 are called
// for NaN, infinities and |x| > 704, where the results over- or underflow).
//
//   exp:   pow.hpp's e^y with y = x exactly: 2^(m / 128) e^s, m = round(128 x / ln2),
//          |s| <= ln2 / 256, e^s - 1 by degree 5, 2^(m / 128) from the 128-entry table.
//   expm1: for |x| <= 1 the series x + x^2 (1/2! + x (1/3! + ... + x / 19!)) (no cancellation
//          and no table); beyond, e^x - 1 with e^x as above (|e^x - 1| > 0.63 there, so the
//          subtraction loses at most a bit).
//
// Internal linkage on purpose (the anonymous namespace), as pow.hpp.

#include <cmath>

#include "quadmc/model/pow.hpp"

namespace quadmc::model {
namespace {  // NOLINT(cert-dcl59-cpp, google-build-namespaces): see above

namespace exp_detail {

constexpr double kSeriesLimit = 1.0;  // expm1 by its series for |x| up to here

// x + x^2 (1/2! + x (1/3! + ... + x / 19!)): 1/n! correctly rounded (n! is a double exactly, its
// odd part has at most 41 bits, and the division rounds once). The first term left out,
// x^20 / 20!, is below 2^-60 of |e^x - 1| for |x| <= 1.
[[gnu::always_inline]] inline double expm1_series(double x) {
  constexpr double c[18] = {1.0 / 2.0,
                            1.0 / 6.0,
                            1.0 / 24.0,
                            1.0 / 120.0,
                            1.0 / 720.0,
                            1.0 / 5040.0,
                            1.0 / 40320.0,
                            1.0 / 362880.0,
                            1.0 / 3628800.0,
                            1.0 / 39916800.0,
                            1.0 / 479001600.0,
                            1.0 / 6227020800.0,
                            1.0 / 87178291200.0,
                            1.0 / 1307674368000.0,
                            1.0 / 20922789888000.0,
                            1.0 / 355687428096000.0,
                            1.0 / 6402373705728000.0,
                            1.0 / 121645100408832000.0};
  // Horner's steps written out: a loop of 17 is past what GCC unrolls completely, and the lanes'
  // loop around it would then not vectorise.
  double p = c[17];
  p = c[16] + x * p;
  p = c[15] + x * p;
  p = c[14] + x * p;
  p = c[13] + x * p;
  p = c[12] + x * p;
  p = c[11] + x * p;
  p = c[10] + x * p;
  p = c[9] + x * p;
  p = c[8] + x * p;
  p = c[7] + x * p;
  p = c[6] + x * p;
  p = c[5] + x * p;
  p = c[4] + x * p;
  p = c[3] + x * p;
  p = c[2] + x * p;
  p = c[1] + x * p;
  p = c[0] + x * p;
  return x + (x * x) * p;
}

// Whether x is off the fast path: |x| past pow.hpp's limit, an infinity or NaN.
[[gnu::always_inline]] inline bool special(double x) {
  return !(std::fabs(x) <= pow_detail::kNearLimit);
}

}  // namespace exp_detail

// r[i] = e^x[i] for B lanes; the same bits in every lane whatever B.
template <int B>
[[gnu::always_inline]] inline void exp_lanes(const double* __restrict x, double* __restrict r) {
  for (int i = 0; i < B; ++i) r[i] = pow_detail::exp_near({x[i], 0.0});
  for (int i = 0; i < B; ++i)
    if (exp_detail::special(x[i])) [[unlikely]]
      r[i] = std::exp(x[i]);
}

// r[i] = e^x[i] - 1 for B lanes; the same bits in every lane whatever B. Both forms are worked
// out in every lane and one picked by a bit mask (no branch, so the lanes vectorise).
template <int B>
[[gnu::always_inline]] inline void expm1_lanes(const double* __restrict x, double* __restrict r) {
  for (int i = 0; i < B; ++i) {
    const double near = exp_detail::expm1_series(x[i]);
    const double far = pow_detail::exp_near({x[i], 0.0}) - 1.0;
    const double r_i = pow_detail::pick(std::fabs(x[i]) <= exp_detail::kSeriesLimit, near, far);
    r[i] = pow_detail::pick(x[i] == 0.0, x[i], r_i);  // -0 stays -0 (the series gives +0)
  }
  for (int i = 0; i < B; ++i)
    if (exp_detail::special(x[i])) [[unlikely]]
      r[i] = std::expm1(x[i]);
}

// e^x and e^x - 1, one lane.
[[gnu::always_inline]] inline double exp(double x) {
  double r;
  exp_lanes<1>(&x, &r);
  return r;
}
[[gnu::always_inline]] inline double expm1(double x) {
  double r;
  expm1_lanes<1>(&x, &r);
  return r;
}

}  // namespace
}  // namespace quadmc::model
