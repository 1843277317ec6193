#include "quadmc/random/distributions.hpp"

#include <cmath>
#include <numbers>

namespace quadmc::random {

namespace {

// Horner evaluation of c[0] + c[1] x + ... + c[N-1] x^(N-1).
template <std::size_t N>
double poly(const double (&c)[N], double x) noexcept {
  double s = c[N - 1];
  for (std::size_t i = N - 1; i-- > 0;) s = s * x + c[i];
  return s;
}

// Wichura (1988), Algorithm AS 241, PPND16: coefficients as published (Applied Statistics 37,
// 477-484), lowest order first.
constexpr double kA[] = {3.3871328727963666080,   1.3314166789178437745e2, 1.9715909503065514427e3,
                         1.3731693765509461125e4, 4.5921953931549871457e4, 6.7265770927008700853e4,
                         3.3430575583588128105e4, 2.5090809287301226727e3};
constexpr double kB[] = {1.0,
                         4.2313330701600911252e1,
                         6.8718700749205790830e2,
                         5.3941960214247511077e3,
                         2.1213794301586595867e4,
                         3.9307895800092710610e4,
                         2.8729085735721942674e4,
                         5.2264952788528545610e3};
constexpr double kC[] = {1.42343711074968357734,    4.63033784615654529590,
                         5.76949722146069140550,    3.64784832476320460504,
                         1.27045825245236838258,    2.41780725177450611770e-1,
                         2.27238449892691845833e-2, 7.74545014278341407640e-4};
constexpr double kD[] = {1.0,
                         2.05319162663775882187,
                         1.67638483018380384940,
                         6.89767334985100004550e-1,
                         1.48103976427480074590e-1,
                         1.51986665636164571966e-2,
                         5.47593808499534494600e-4,
                         1.05075007164441684324e-9};
constexpr double kE[] = {6.65790464350110377720,    5.46378491116411436990,
                         1.78482653991729133580,    2.96560571828504891230e-1,
                         2.65321895265761230930e-2, 1.24266094738807843860e-3,
                         2.71155556874348757815e-5, 2.01033439929228813265e-7};
constexpr double kF[] = {1.0,
                         5.99832206555887937690e-1,
                         1.36929880922735805310e-1,
                         1.48753612908506148525e-2,
                         7.86869131145613259100e-4,
                         1.84631831751005468180e-5,
                         1.42151175831644588870e-7,
                         2.04426310338993978564e-15};

}  // namespace

double normal_cdf(double x) noexcept {
  return 0.5 * std::erfc(-x / std::numbers::sqrt2);
}

double normal_ccdf(double x) noexcept {
  return 0.5 * std::erfc(x / std::numbers::sqrt2);
}

double normal_quantile(double p) noexcept {
  if (std::isnan(p) || p < 0.0 || p > 1.0) return std::numeric_limits<double>::quiet_NaN();
  if (p == 0.0) return -kInf;
  if (p == 1.0) return kInf;
  const double q = p - 0.5;
  if (std::fabs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q * poly(kA, r) / poly(kB, r);
  }
  double r = q < 0.0 ? p : 1.0 - p;
  r = std::sqrt(-std::log(r));
  double z;
  if (r <= 5.0) {
    r -= 1.6;
    z = poly(kC, r) / poly(kD, r);
  } else {
    r -= 5.0;
    z = poly(kE, r) / poly(kF, r);
  }
  return q < 0.0 ? -z : z;
}

double Normal::quantile(double u) const noexcept {
  if (sd == 0.0) return mean;  // degenerate: a fixed value (bounds are then irrelevant)
  if (lower == -kInf && upper == kInf) return mean + sd * normal_quantile(u);
  // Standardised bounds; if both lie above the mean, work on the mirror image so that the CDF
  // values stay small (the lower tail is where erfc and AS 241 keep full relative precision).
  double a = (lower - mean) / sd, b = (upper - mean) / sd;
  const bool mirror = a > 0.0;
  if (mirror) {
    const double t = a;
    a = -b;
    b = -t;
    u = 1.0 - u;
  }
  const double pa = normal_cdf(a), pb = normal_cdf(b);
  double z = normal_quantile(pa + u * (pb - pa));
  // Round-off can put z a hair outside [a, b]: clamp so that the truncation is exact.
  z = std::fmin(std::fmax(z, a), b);
  if (mirror) z = -z;
  return mean + sd * z;
}

double LogNormal::quantile(double u) const noexcept {
  return std::exp(mu + sigma * normal_quantile(u));
}

std::size_t Choice::index(double u) const noexcept {
  double total = 0.0;
  for (double w : weights) total += w;
  const double target = u * total;
  double cum = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    cum += weights[i];
    if (target < cum) return i;
  }
  // u -> 1 with round-off: the last choice with positive weight.
  for (std::size_t i = weights.size(); i-- > 0;)
    if (weights[i] > 0.0) return i;
  return 0;
}

std::int64_t IntegerUniform::value(double u) const noexcept {
  const double span = static_cast<double>(upper - lower) + 1.0;
  const auto k = static_cast<std::int64_t>(std::floor(u * span));
  return lower + (k > upper - lower ? upper - lower : (k < 0 ? 0 : k));
}

Support support(const Distribution& d) noexcept {
  struct Visitor {
    Support operator()(const Uniform& x) const { return {x.lower, x.upper}; }
    Support operator()(const Normal& x) const {
      if (x.sd == 0.0) return {x.mean, x.mean};
      return {x.lower, x.upper};
    }
    Support operator()(const LogNormal& x) const {
      if (x.sigma == 0.0) return {std::exp(x.mu), std::exp(x.mu)};
      return {std::numeric_limits<double>::min(), kInf};
    }
    Support operator()(const Choice& x) const {
      return {0.0, static_cast<double>(x.weights.empty() ? 0 : x.weights.size() - 1)};
    }
    Support operator()(const IntegerUniform& x) const {
      return {static_cast<double>(x.lower), static_cast<double>(x.upper)};
    }
  };
  return std::visit(Visitor{}, d);
}

double quantile(const Distribution& d, double u) noexcept {
  return std::visit([u](const auto& x) { return x.quantile(u); }, d);
}

double sample(const Distribution& d, Stream& s) noexcept {
  return quantile(d, s.uniform_open());
}

}  // namespace quadmc::random
