#pragma once
// One integrator step of the flight model over [t, t + dt] with the inputs held (zero-order hold),
// as the flight loop uses it: RK4 (one step) or Dormand-Prince (adaptive over the interval, with
// cfg.integrator's tolerances), chosen by cfg.integrator.kind. After the step the attitude
// quaternion is renormalised (q / |q|, the sign chosen so qw >= 0) and rotor speeds are clipped
// at 0: this is the one place the state is projected back onto its constraints.

#include "quadmc/config/params.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/state.hpp"

namespace quadmc::model {

StateVector step(const Plant& p, const Factors& f, double t, const StateVector& x, const Inputs& u,
                 double dt);
// The same, working out the plant's constants on every call (for tests and one-off use).
StateVector step(const FlightConfig& cfg, const Factors& f, double t, const StateVector& x,
                 const Inputs& u, double dt);

}  // namespace quadmc::model
