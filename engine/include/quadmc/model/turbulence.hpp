#pragma once
// Variable wind component V_v (ours, MODEL.md section 5): seeded Dryden turbulence,
// MIL-F-8785C low altitude (h < 1000 ft), h in feet:
//   L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
//   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4,
// with h floored at min_altitude (and capped at 1000 ft, the model's range) and the airspeed
// floored at min_airspeed, so hover is defined. Time constants tau = L / V.
//   u (longitudinal, along the mean wind direction) and v (lateral, horizontal): first-order
//     filters (Dryden u form), exact discretisation u' = a u + sqrt(1 - a^2) n, a = exp(-dt/tau);
//     autocorrelation sigma^2 exp(-|s|/tau).
//   w (vertical, along Yg): the second-order Dryden form (1 + sqrt(3) tau s)/(1 + tau s)^2,
//     exactly discretised (2 states); autocorrelation sigma^2 (1 - |s|/(2 tau)) exp(-|s|/tau).
// The state is kept in unit-variance coordinates, so a change of altitude or airspeed rescales the
// output without a transient. Each step draws exactly kNormalsPerStep normals (common random
// numbers: every variant of a sample sees the same noise).

#include <Eigen/Core>

#include "quadmc/config/params.hpp"
#include "quadmc/model/dryden_altitude.hpp"
#include "quadmc/model/dryden_series.hpp"
#include "quadmc/random/stream.hpp"

namespace quadmc::model::turbulence {

inline constexpr int kNormalsPerStep = 4;

struct State {
  double u = 0.0;   // longitudinal, unit variance
  double v = 0.0;   // lateral, unit variance
  double w1 = 0.0;  // vertical filter states (scaled: stationary covariance [[1/4,1/4],[1/4,1/2]])
  double w2 = 0.0;
};

// Dryden scales at one altitude and airspeed.
struct Scales {
  double sigma_u = 0.0, sigma_v = 0.0, sigma_w = 0.0;  // m/s
  double tau_u = 0.0, tau_v = 0.0, tau_w = 0.0;        // s (L / V)
};
Scales scales(const Turbulence& p, double altitude, double airspeed);
// The part that depends on the altitude alone (two powers), at h_ft = the floored, capped altitude
// in feet; scales() is altitude_scales() then scales(a, p, airspeed).
struct AltitudeScales {
  double h_ft = -1.0;  // ft; -1: none yet
  double Lw = 0.0, Luv = 0.0, sigma_w = 0.0, sigma_uv = 0.0;
};
AltitudeScales altitude_scales(const Turbulence& p, double altitude);
// Its pieces: h_ft, the base b = 0.177 + 0.000823 h_ft, and the scales from b^kAltitudeExponents[0]
// and b^kAltitudeExponents[1] (model::pow's values, at any width; dryden_altitude.hpp). The
// lockstep kernel performs the same operations at its width (kernel.inl, turbulence<B>).
double altitude_ft(const Turbulence& p, double altitude);
double altitude_base(double h_ft);
AltitudeScales altitude_scales_of(const Turbulence& p, double h_ft, const double power[2]);
Scales scales(const AltitudeScales& a, const Turbulence& p, double airspeed);
// The same values as scales(p, altitude, airspeed), the altitude part reused from `memo` while
// h_ft is unchanged (below min_altitude it always is).
Scales scales(const Turbulence& p, double altitude, double airspeed, AltitudeScales& memo);

// A state drawn from the stationary distribution (draws kNormalsPerStep normals).
State stationary_start(random::Stream& rng);

// I_n(x) = integral_0^x s^n exp(-2 s) ds, n = 0, 1, 2: the vertical filter's noise covariance at
// x = dt / tau_w: the series of dryden_series.hpp below kSeriesBelow, closed forms from there.
void moment_integrals(double x, double& i0, double& i1, double& i2);

// Advance by dt at the given altitude [m] and airspeed [m/s]; draws kNormalsPerStep normals.
State step(const State& s, const Turbulence& p, double dt, double altitude, double airspeed,
           random::Stream& rng);
// The same with the scales at hand (the flight loop works them out once per step for step()
// and inertial()).
State step(const State& s, const Scales& sc, double dt, random::Stream& rng);
// The same with the step's kNormalsPerStep normals drawn already (draw_normals): runs flown in
// lockstep on one stream (common random numbers) draw them once for all.
State step(const State& s, const Scales& sc, double dt, const double* normals);
// The same with moment_integrals(dt / sc.tau_w) at hand.
State step(const State& s, const Scales& sc, double dt, const double* normals,
           const double moments[3]);
// The next kNormalsPerStep normals of `rng`, in the order step() uses them.
void draw_normals(random::Stream& rng, double* normals);

// Turbulent velocity [u, v, w] along (longitudinal, lateral, vertical) [m/s].
Eigen::Vector3d components(const State& s, const Turbulence& p, double altitude, double airspeed);
Eigen::Vector3d components(const State& s, const Scales& sc);

// The same in the inertial frame: u along e_w = [cos psi_w, 0, -sin psi_w], v along
// e_lat = [-sin psi_w, 0, -cos psi_w] = e_y x e_w, w along Yg.
Eigen::Vector3d inertial(const State& s, const Wind& wind, double altitude, double airspeed);
// The same with the scales and the mean wind direction e_w (MeanWind::direction) at hand.
Eigen::Vector3d inertial(const State& s, const Scales& sc, const Eigen::Vector3d& e_w);

}  // namespace quadmc::model::turbulence
