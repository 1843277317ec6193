#pragma once
// The constants of the Dryden vertical filter's noise-covariance series
// (turbulence::moment_integrals), in a header of their own: the lockstep kernel sums the same
// series at its instruction set's width (engine/src/model/lanes/dryden.inl) and includes
// nothing else of the model, whose inline code must not be compiled for its instruction set.
//   I_n(x) = sum_k (-2)^k x^(n+k+1) / (k! (n+k+1)), n = 0, 1, 2, for x < kSeriesBelow
// (the closed forms cancel catastrophically when dt << tau, the usual case).

namespace quadmc::model::turbulence {

inline constexpr double kSeriesBelow = 0.5;
inline constexpr int kSeriesTerms = 40;           // at most; at x = 0.5, 20 are needed
inline constexpr double kSeriesTermTiny = 1e-18;  // stop once |(-2x)^k / k!| is below this

// 1 / n for n = 1 .. kSeriesTerms + 2 (entry 0 unused): the series multiplies by them where it
// would divide by n (a division is several times a product's cost in the lanes).
struct SeriesInverses {
  double v[kSeriesTerms + 3];
  constexpr SeriesInverses() : v{} {
    for (int n = 1; n < kSeriesTerms + 3; ++n) v[n] = 1.0 / n;
  }
};
inline constexpr SeriesInverses kSeriesInverse{};

// I_0, I_1, I_2 at x: the series below kSeriesBelow, the closed forms (glibc's exp) above
// (turbulence.cpp; declared in turbulence.hpp too).
void moment_integrals(double x, double& i0, double& i1, double& i2);

}  // namespace quadmc::model::turbulence
