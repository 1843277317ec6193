#pragma once
// The project's own probability distributions (std:: distributions differ between standard
// libraries). Every distribution is sampled by inversion: x = quantile(u) with u uniform on (0, 1),
// so one uniform per draw, and a low-discrepancy or stratified design can feed the same quantile.
// Changing any formula here changes results: it is a results-format version change.

#include <cstdint>
#include <limits>
#include <variant>
#include <vector>

#include "quadmc/random/stream.hpp"

namespace quadmc::random {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// Standard normal CDF, Phi(x) = erfc(-x / sqrt 2) / 2 (accurate in the lower tail).
double normal_cdf(double x) noexcept;
// Upper tail 1 - Phi(x), accurate for large x.
double normal_ccdf(double x) noexcept;
// Inverse of Phi on (0, 1): Wichura's AS241 (PPND16), relative accuracy about 1e-16.
// Returns -inf at 0 and +inf at 1, NaN outside [0, 1].
double normal_quantile(double p) noexcept;

// Uniform on [lower, upper).
struct Uniform {
  double lower = 0.0, upper = 1.0;
  double quantile(double u) const noexcept { return lower + (upper - lower) * u; }
};

// Normal(mean, sd), optionally truncated to [lower, upper] (infinite bounds = no truncation).
// Truncation is by inversion, not rejection: u is mapped into [Phi(a), Phi(b)] and inverted, so
// every draw costs one uniform and stratified designs stay stratified. Both bounds in the upper
// tail are handled through the mirror image, which keeps far-tail truncation accurate.
struct Normal {
  double mean = 0.0, sd = 1.0;
  double lower = -kInf, upper = kInf;
  double quantile(double u) const noexcept;
};

// exp(Normal(mu, sigma)): mu and sigma are of the logarithm; the median is exp(mu).
struct LogNormal {
  double mu = 0.0, sigma = 1.0;
  double quantile(double u) const noexcept;
};

// Index i in [0, weights.size()) with probability weights[i] / sum (weights >= 0, sum > 0):
// the first i whose cumulative weight exceeds u * sum.
struct Choice {
  std::vector<double> weights;
  std::size_t index(double u) const noexcept;
  double quantile(double u) const noexcept { return static_cast<double>(index(u)); }
};

// Integer uniform on {lower, ..., upper} (both included): floor(lower + u (upper - lower + 1)).
struct IntegerUniform {
  std::int64_t lower = 0, upper = 1;
  std::int64_t value(double u) const noexcept;
  double quantile(double u) const noexcept { return static_cast<double>(value(u)); }
};

using Distribution = std::variant<Uniform, Normal, LogNormal, Choice, IntegerUniform>;

// Closed hull [lo, hi] of the values a distribution can take (infinite where unbounded; the
// lognormal's lower end is the smallest positive double).
struct Support {
  double lo, hi;
};
Support support(const Distribution& d) noexcept;

// The inverse CDF of any distribution at u in (0, 1).
double quantile(const Distribution& d, double u) noexcept;
// One draw from the stream: quantile(d, s.uniform_open()).
double sample(const Distribution& d, Stream& s) noexcept;

}  // namespace quadmc::random
