#include "quadmc/model/turbulence.hpp"

#include <algorithm>
#include <cmath>

#include "quadmc/model/exp.hpp"
#include "quadmc/model/pow.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::model::turbulence {
namespace {

const double kSqrt3 = std::sqrt(3.0);

}  // namespace

// I_n(x) = integral_0^x s^n exp(-2 s) ds for n = 0, 1, 2: the discrete noise covariance of the
// second-order filter in its scaled coordinates. Series for small x (the closed forms cancel
// catastrophically when dt << tau, the usual case), closed forms otherwise.
void moment_integrals(double x, double& i0, double& i1, double& i2) {
  if (x < kSeriesBelow) {
    // s^n e^{-2s} = sum_k (-2)^k s^{n+k}/k!  =>  I_n = sum_k (-2)^k x^{n+k+1} / (k! (n+k+1)).
    double term = 1.0;  // (-2x)^k / k!
    i0 = i1 = i2 = 0.0;
    for (int k = 0; k < kSeriesTerms; ++k) {
      const double* inv = kSeriesInverse.v;  // 1 / n
      i0 += term * x * inv[k + 1];
      i1 += term * x * x * inv[k + 2];
      i2 += term * x * x * x * inv[k + 3];
      term *= -2.0 * x * inv[k + 1];
      if (std::abs(term) < kSeriesTermTiny) break;
    }
    return;
  }
  const double e = model::exp(-2.0 * x);
  i0 = (1.0 - e) / 2.0;
  i1 = (1.0 - e * (1.0 + 2.0 * x)) / 4.0;
  i2 = (2.0 - e * (2.0 + 4.0 * x + 4.0 * x * x)) / 8.0;
}

double altitude_ft(const Turbulence& p, double altitude) {
  return std::clamp(std::max(altitude, p.min_altitude) / kFoot, 0.0, kMaxAltitudeFt);
}

double altitude_base(double h_ft) {
  return kAltitudeBase[0] + kAltitudeBase[1] * h_ft;
}

AltitudeScales altitude_scales_of(const Turbulence& p, double h_ft, const double power[2]) {
  AltitudeScales a;
  a.h_ft = h_ft;
  a.Lw = a.h_ft * kFoot;
  a.Luv = a.h_ft / power[0] * kFoot;
  a.sigma_w = 0.1 * p.w20;
  a.sigma_uv = a.sigma_w / power[1];
  return a;
}

AltitudeScales altitude_scales(const Turbulence& p, double altitude) {
  const double h_ft = altitude_ft(p, altitude);
  const double k = altitude_base(h_ft);
  const double base[2] = {k, k};
  double power[2];
  model::pow_lanes<2>(base, kAltitudeExponents, power);
  return altitude_scales_of(p, h_ft, power);
}

Scales scales(const AltitudeScales& a, const Turbulence& p, double airspeed) {
  const double V = std::max(airspeed, p.min_airspeed);
  Scales s;
  s.sigma_w = a.sigma_w;
  s.sigma_u = s.sigma_v = a.sigma_uv;
  s.tau_u = s.tau_v = a.Luv / V;
  s.tau_w = a.Lw / V;
  return s;
}

Scales scales(const Turbulence& p, double altitude, double airspeed) {
  return scales(altitude_scales(p, altitude), p, airspeed);
}

Scales scales(const Turbulence& p, double altitude, double airspeed, AltitudeScales& memo) {
  const double h_ft = altitude_ft(p, altitude);
  if (!(memo.h_ft == h_ft)) memo = altitude_scales(p, altitude);
  return scales(memo, p, airspeed);
}

State stationary_start(random::Stream& rng) {
  State s;
  s.u = rng.normal();
  s.v = rng.normal();
  // Cholesky of [[1/4, 1/4], [1/4, 1/2]] = [[1/2, 0], [1/2, 1/2]].
  const double n1 = rng.normal(), n2 = rng.normal();
  s.w1 = 0.5 * n1;
  s.w2 = 0.5 * n1 + 0.5 * n2;
  return s;
}

State step(const State& s, const Turbulence& p, double dt, double altitude, double airspeed,
           random::Stream& rng) {
  return step(s, scales(p, altitude, airspeed), dt, rng);
}

State step(const State& s, const Scales& sc, double dt, random::Stream& rng) {
  // Always draw the same number of normals, in the same order.
  double normals[kNormalsPerStep];
  draw_normals(rng, normals);
  return step(s, sc, dt, normals);
}

void draw_normals(random::Stream& rng, double* normals) {
  for (int i = 0; i < kNormalsPerStep; ++i) normals[i] = rng.normal();
}

State step(const State& s, const Scales& sc, double dt, const double* normals) {
  double moments[3];
  moment_integrals(dt / sc.tau_w, moments[0], moments[1], moments[2]);
  return step(s, sc, dt, normals, moments);
}

State step(const State& s, const Scales& sc, double dt, const double* normals,
           const double moments[3]) {
  const double nu = normals[0], nv = normals[1], n1 = normals[2], n2 = normals[3];
  State o;
  // First order: exact OU update; sqrt(1 - a^2) via expm1 for accuracy at dt << tau.
  // tau_u == tau_v (Dryden low altitude): the same exp and expm1 serve both, the same values.
  const bool uv = sc.tau_v == sc.tau_u;
  // model::exp and expm1 (exp.hpp): the lockstep kernel computes the same bits at its width.
  const double au = model::exp(-dt / sc.tau_u), av = uv ? au : model::exp(-dt / sc.tau_v);
  const double bu = std::sqrt(-model::expm1(-2.0 * dt / sc.tau_u));
  const double bv = uv ? bu : std::sqrt(-model::expm1(-2.0 * dt / sc.tau_v));
  o.u = au * s.u + bu * nu;
  o.v = av * s.v + bv * nv;
  // Second order, scaled coordinates y1 = p^{3/2} x1, y2 = p^{1/2} x2 of x' = [[-p,1],[0,-p]] x +
  // [0,1] xi (p = 1/tau, unit white noise): transition e^{-x} [[1, x], [0, 1]] with x = dt p and
  // noise covariance [[I2, I1], [I1, I0]](x); output (1 - sqrt3) y1 + sqrt3 y2 has unit variance.
  const double x = dt / sc.tau_w;
  const double a = model::exp(-x);
  const double i0 = moments[0], i1 = moments[1], i2 = moments[2];
  const double l11 = std::sqrt(i2);
  const double l21 = i1 / l11;
  const double l22 = std::sqrt(std::max(i0 - l21 * l21, 0.0));
  o.w1 = a * (s.w1 + x * s.w2) + l11 * n1;
  o.w2 = a * s.w2 + l21 * n1 + l22 * n2;
  return o;
}

Eigen::Vector3d components(const State& s, const Turbulence& p, double altitude, double airspeed) {
  return components(s, scales(p, altitude, airspeed));
}

Eigen::Vector3d components(const State& s, const Scales& sc) {
  return {sc.sigma_u * s.u, sc.sigma_v * s.v, sc.sigma_w * ((1.0 - kSqrt3) * s.w1 + kSqrt3 * s.w2)};
}

Eigen::Vector3d inertial(const State& s, const Wind& wind, double altitude, double airspeed) {
  return inertial(s, scales(wind.turbulence, altitude, airspeed), wind_direction(wind));
}

Eigen::Vector3d inertial(const State& s, const Scales& sc, const Eigen::Vector3d& e_w) {
  const Eigen::Vector3d c = components(s, sc);
  const Eigen::Vector3d e_lat{e_w.z(), 0.0, -e_w.x()};  // e_y x e_w = [-sin psi_w, 0, -cos psi_w]
  return c[0] * e_w + c[1] * e_lat + c[2] * Eigen::Vector3d::UnitY();
}

}  // namespace quadmc::model::turbulence
