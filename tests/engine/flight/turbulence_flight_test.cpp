// Turbulence as a flight sees it: the turbulent velocity the flight loop adds to the
// wind, recorded at every step of a long hover, against the Dryden forms (MIL-F-8785C low
// altitude, docs/model.md "Turbulence") worked out here from the flight's own altitude and
// airspeed -- independently of engine/src/model/turbulence.cpp. The unit tests of that file
// check the filter; this checks what reaches the vehicle: its intensity (a factor on the velocity
// the loop adds, the wrong altitude or units), its direction (u along the mean wind, v lateral,
// w vertical) and its spectrum (the time constants L / V at the flight's airspeed).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include "quadmc/flight/flight.hpp"
#include "quadmc/model/wind.hpp"
#include "support/tolerance.hpp"

namespace quadmc::flight {
namespace {

namespace tl = test::tolerance;
constexpr double kFt = 0.3048;

// Dryden low-altitude scales from the formulas of docs/model.md (h in feet, floored at
// min_altitude and capped at 1000 ft; airspeed floored at min_airspeed).
struct Dryden {
  double sigma_uv, sigma_w, tau_uv, tau_w;
};
Dryden dryden(const Turbulence& p, double altitude_m, double airspeed) {
  const double h = std::min(std::max(altitude_m, p.min_altitude) / kFt, 1000.0);
  const double V = std::max(airspeed, p.min_airspeed);
  const double k = 0.177 + 0.000823 * h;
  const double sigma_w = 0.1 * p.w20;
  return {sigma_w / std::pow(k, 0.4), sigma_w, h / std::pow(k, 1.2) * kFt / V, h * kFt / V};
}

// Samples after the climb to the hover altitude (20 s).
constexpr std::size_t kSkip = 20000;

// Keeps, per step, the turbulent velocity in (longitudinal, lateral, vertical) components, and
// the altitude and airspeed it was drawn at (those of the start of the step: the loop holds the
// turbulence over the step).
class TurbulenceProbe final : public Observer {
 public:
  explicit TurbulenceProbe(const FlightConfig& cfg)
      : cfg_(cfg),
        mean_(cfg.wind),
        e_w_(std::cos(cfg.wind.direction), 0.0, -std::sin(cfg.wind.direction)) {}
  void on_start(const StepSample& s) override { remember(s); }
  void on_step(const StepSample& s) override {
    const Eigen::Vector3d turb = s.wind_inertial - mean_.at(s.t, s.position.y());
    const Eigen::Vector3d e_lat(-std::sin(cfg_.wind.direction), 0.0,
                                -std::cos(cfg_.wind.direction));
    const Dryden d = dryden(cfg_.wind.turbulence, prev_altitude_, prev_airspeed_);
    u.push_back(turb.dot(e_w_) / d.sigma_uv);
    v.push_back(turb.dot(e_lat) / d.sigma_uv);
    w.push_back(turb.y() / d.sigma_w);
    if (u.size() > kSkip) {  // after the climb
      tau_uv += d.tau_uv;
      tau_w += d.tau_w;
      altitude += prev_altitude_;
      ++count;
    }
    remember(s);
  }
  std::vector<double> u, v, w;
  double tau_uv = 0.0, tau_w = 0.0, altitude = 0.0;  // sums over the `count` samples after kSkip
  long count = 0;

 private:
  void remember(const StepSample& s) {
    prev_altitude_ = s.position.y();
    prev_airspeed_ = (s.velocity_inertial - mean_.at(s.t, s.position.y())).norm();
  }
  const FlightConfig& cfg_;
  model::MeanWind mean_;
  Eigen::Vector3d e_w_;
  double prev_altitude_ = 0.0, prev_airspeed_ = 0.0;
};

// A hover at 5 m (16.4 ft, above the 10 ft floor, so the altitude law matters) in a steady
// 80 m/s mean wind (94 m/s at 5 m; short time constants tau_u = 0.39 s, tau_w = 0.053 s, so the
// statistics are tight), 2000 s long. The
// wind factor is off, so the vehicle just hovers; the turbulence is stepped and recorded anyway
// (flight.hpp), with the airspeed relative to the mean wind.
struct TurbulentHover {
  FlightConfig cfg;
  TurbulenceProbe probe;
  Outcome outcome;
  static FlightConfig config() {
    FlightConfig c;
    c.scenario.duration = 2000.0;
    c.scenario.hover_altitude = 5.0;
    c.scenario.maneuver_start = 3000.0;  // hover the whole flight
    c.wind.initial_speed = 80.0;
    c.wind.max_speed = 80.0;
    c.wind.gusts.clear();
    c.wind.direction = 0.5;  // u and v then both have x and z parts
    c.wind.turbulence.enabled = true;
    return c;
  }
  TurbulentHover() : cfg(config()), probe(cfg) {
    random::Stream rng(2026, 7, random::Purpose::turbulence);
    Observer* obs[] = {&probe};
    outcome = fly(cfg, Factors{}, &rng, obs);
  }
};
const TurbulentHover& hover() {
  static const TurbulentHover h;
  return h;
}

double mean_square(const std::vector<double>& x) {
  double s = 0.0;
  for (std::size_t i = kSkip; i < x.size(); ++i) s += x[i] * x[i];
  return s / static_cast<double>(x.size() - kSkip);
}
double autocorrelation(const std::vector<double>& x, std::size_t lag) {
  double s = 0.0;
  for (std::size_t i = kSkip; i + lag < x.size(); ++i) s += x[i] * x[i + lag];
  return s / static_cast<double>(x.size() - kSkip - lag) / mean_square(x);
}

// Two-sided power spectral density of unit-variance Dryden processes (integral over omega / 2 pi
// = 1): u, v: 2 tau / (1 + (omega tau)^2); w: tau (1 + 3 (omega tau)^2) / (1 + (omega tau)^2)^2.
double psd_uv(double omega, double tau) {
  const double x = omega * tau;
  return 2.0 * tau / (1.0 + x * x);
}
double psd_w(double omega, double tau) {
  const double x = omega * tau;
  return tau * (1.0 + 3.0 * x * x) / ((1.0 + x * x) * (1.0 + x * x));
}

// Welch estimate (Hann window, non-overlapping segments of `seg` samples) over the DFT bins
// [bin, bin + bins), dt |sum w x e^-i omega n dt|^2 / sum w^2 averaged over the segments, divided
// by the analytic density `psd(omega)` at each bin; returns the mean ratio (1 when they agree).
template <class Psd>
double welch_ratio(const std::vector<double>& x, std::size_t seg, std::size_t bin, std::size_t bins,
                   double dt, const Psd& psd) {
  std::vector<double> win(seg);
  double w2 = 0.0;
  for (std::size_t n = 0; n < seg; ++n) {
    win[n] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(n) /
                                  static_cast<double>(seg));
    w2 += win[n] * win[n];
  }
  double ratio = 0.0;
  for (std::size_t b = bin; b < bin + bins; ++b) {
    const double om =
        2.0 * std::numbers::pi * static_cast<double>(b) / (static_cast<double>(seg) * dt);
    const std::complex<double> rot = std::polar(1.0, -om * dt);
    double sum = 0.0;
    int segments = 0;
    for (std::size_t start = kSkip; start + seg <= x.size(); start += seg, ++segments) {
      std::complex<double> acc = 0.0, ph = 1.0;  // a rotating phasor, renormalised now and then
      for (std::size_t n = 0; n < seg; ++n) {
        acc += win[n] * x[start + n] * ph;
        ph *= rot;
        if (n % 1024 == 1023) ph /= std::abs(ph);
      }
      sum += dt * std::norm(acc) / w2;
    }
    ratio += sum / segments / psd(om);
  }
  return ratio / static_cast<double>(bins);
}

TEST(TurbulenceInFlight, HoverFliesTheWholeScenarioAtTheHoverAltitude) {
  const auto& h = hover();
  ASSERT_EQ(h.outcome.status, Status::ok) << h.outcome.message;
  ASSERT_EQ(h.probe.u.size(), 2000000u);
  EXPECT_NEAR(h.probe.altitude / h.probe.count, 5.0, 0.1);
}

// Normalised by the local Dryden sigma, each component has unit variance (tolerances: see
// tests/support/tolerance.hpp).
TEST(TurbulenceInFlight, IntensityIsTheDrydenSigmaAtTheFlightsAltitude) {
  const auto& p = hover().probe;
  const double tol = tl::kDrydenFlightSigma;
  std::printf("[ intensity ] sigma / Dryden sigma: %.4f (u), %.4f (v), %.4f (w)\n",
              std::sqrt(mean_square(p.u)), std::sqrt(mean_square(p.v)),
              std::sqrt(mean_square(p.w)));
  EXPECT_NEAR(std::sqrt(mean_square(p.u)), 1.0, tol) << "longitudinal";
  EXPECT_NEAR(std::sqrt(mean_square(p.v)), 1.0, tol) << "lateral";
  EXPECT_NEAR(std::sqrt(mean_square(p.w)), 1.0, tol / 2.0) << "vertical";
  // The components are uncorrelated: a wrong direction (u along x instead of e_w) mixes them.
  double uv = 0.0, uw = 0.0;
  for (std::size_t i = kSkip; i < p.u.size(); ++i) {
    uv += p.u[i] * p.v[i];
    uw += p.u[i] * p.w[i];
  }
  const double n = static_cast<double>(p.u.size() - kSkip);
  EXPECT_NEAR(uv / n, 0.0, tl::kDrydenFlightCorrelation);
  EXPECT_NEAR(uw / n, 0.0, tl::kDrydenFlightCorrelation);
}

// Autocorrelation at lags tau/2, tau, 2 tau of the local time constant (L / V at the recorded
// altitude and airspeed) against e^-s/tau (u, v) and (1 - s / 2 tau) e^-s/tau (w).
TEST(TurbulenceInFlight, CorrelationFollowsTheDrydenTimeConstantsAtTheFlightsAirspeed) {
  const auto& p = hover().probe;
  const double dt = hover().cfg.integrator.dt;
  const double tau_uv = p.tau_uv / p.count, tau_w = p.tau_w / p.count;
  EXPECT_NEAR(tau_uv, 0.389, 0.01);  // the flight is where the test means it to be
  EXPECT_NEAR(tau_w, 0.0532, 0.002);
  for (double c : {0.5, 1.0, 2.0}) {
    const auto lag_uv = static_cast<std::size_t>(std::lround(c * tau_uv / dt));
    const auto lag_w = static_cast<std::size_t>(std::lround(c * tau_w / dt));
    const double s_uv = static_cast<double>(lag_uv) * dt / tau_uv;
    const double s_w = static_cast<double>(lag_w) * dt / tau_w;
    std::printf("[ correlation ] at %.1f tau: u %.4f, v %.4f (Dryden %.4f); w %.4f (Dryden %.4f)\n",
                c, autocorrelation(p.u, lag_uv), autocorrelation(p.v, lag_uv), std::exp(-s_uv),
                autocorrelation(p.w, lag_w), (1.0 - s_w / 2.0) * std::exp(-s_w));
    EXPECT_NEAR(autocorrelation(p.u, lag_uv), std::exp(-s_uv), tl::kDrydenFlightCorrelation)
        << "u at " << c << " tau";
    EXPECT_NEAR(autocorrelation(p.v, lag_uv), std::exp(-s_uv), tl::kDrydenFlightCorrelation)
        << "v at " << c << " tau";
    EXPECT_NEAR(autocorrelation(p.w, lag_w), (1.0 - s_w / 2.0) * std::exp(-s_w),
                tl::kDrydenFlightCorrelation / 2.0)
        << "w at " << c << " tau";
  }
}

// The spectrum in bands starting at omega tau ~ 0.3, 1.5 and 6 (the last is where a wrong tau
// shows most: the tail is 2 sigma^2 / (omega^2 tau) for u, v and 3 sigma^2 / (omega^2 tau) for w).
TEST(TurbulenceInFlight, SpectrumIsTheDrydenFormAtTheFlightsAirspeed) {
  const auto& p = hover().probe;
  const double dt = hover().cfg.integrator.dt;
  const double tau_uv = p.tau_uv / p.count, tau_w = p.tau_w / p.count;
  // Segments of ~32 tau: 158 (u, v) and 1164 (w) of them; 12 bins per band; u and v pooled.
  const std::size_t seg_uv = 12500, seg_w = 1700, bins = 12;
  auto first_bin = [&](double c, double tau, std::size_t seg) {
    return static_cast<std::size_t>(std::max<long>(
        1, std::lround(c / tau * static_cast<double>(seg) * dt / (2.0 * std::numbers::pi))));
  };
  auto uv = [&](double om) { return psd_uv(om, tau_uv); };
  auto w = [&](double om) { return psd_w(om, tau_w); };
  for (double c : {0.3, 1.5, 6.0}) {
    const std::size_t b_uv = first_bin(c, tau_uv, seg_uv), b_w = first_bin(c, tau_w, seg_w);
    const double r_uv = 0.5 * (welch_ratio(p.u, seg_uv, b_uv, bins, dt, uv) +
                               welch_ratio(p.v, seg_uv, b_uv, bins, dt, uv));
    const double r_w = welch_ratio(p.w, seg_w, b_w, bins, dt, w);
    std::printf("[ spectrum ] omega tau from %.2f: measured / Dryden = %.4f (u, v), %.4f (w)\n", c,
                r_uv, r_w);
    EXPECT_NEAR(r_uv, 1.0, tl::kDrydenFlightSpectrumUV) << "u, v from omega tau = " << c;
    EXPECT_NEAR(r_w, 1.0, tl::kDrydenFlightSpectrumW) << "w from omega tau = " << c;
  }
}

}  // namespace
}  // namespace quadmc::flight
