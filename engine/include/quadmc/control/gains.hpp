#pragma once
// Resolved controller gains for one flight: either placed from the poles in `Controller`
// (docs/controller.md) or taken as given by a study. Immutable during the flight.

#include "quadmc/config/params.hpp"
#include "quadmc/control/derivative.hpp"
#include "quadmc/control/linearisation.hpp"

namespace quadmc::control {

struct Gains {
  PDD2Gains altitude;                            // PD: altitude error -> desired V_y
  PDD2Gains velocity_x, velocity_y, velocity_z;  // PDD2: velocity error -> rotor speed increment
  PDD2Gains yaw;                                 // PD: yaw error -> 2-4 vs 1-3 split
  double hover_speed = 0.0;                      // rad/s, w_h of the vehicle
  double period = 0.01;                          // s, 1 / rate_hz
  double max_climb_rate = 2.0;                   // m/s
  double max_differential = 60.0;                // rad/s
  double max_rotor_speed = 600.0;                // rad/s
  bool tilt_compensation = true;
  DerivativeKind derivative = DerivativeKind::filtered;  // e', e'' of the velocity loops
  DerivativeFilter filter;  // discretised at `period` (used when derivative == filtered)
};

// Pole placement on the hover linearisation of model (20). Throws std::invalid_argument (naming
// the offending pole) when a pole is not strictly negative or finite.
Gains derive_gains(const Controller& c, const Vehicle& v);

// The gains a flight uses: derive_gains() when c.derive_gains, otherwise c's own gains.
Gains resolve_gains(const Controller& c, const Vehicle& v);

// Coefficients [a0, a1, ..., a_{n-1}] of the monic polynomial prod (s - p_i), lowest first.
template <std::size_t N>
std::array<double, N> monic_from_roots(const std::array<double, N>& roots) {
  std::array<double, N + 1> c{};
  c[0] = 1.0;  // c holds the polynomial built so far, lowest order first
  for (std::size_t k = 0; k < N; ++k) {
    for (std::size_t j = k + 1; j > 0; --j) c[j] = c[j - 1] - roots[k] * c[j];
    c[0] = -roots[k] * c[0];
  }
  std::array<double, N> out{};
  for (std::size_t j = 0; j < N; ++j) out[j] = c[j];
  return out;
}

}  // namespace quadmc::control
