#include "quadmc/model/step.hpp"

#include <algorithm>

#include "quadmc/model/integrator.hpp"
#include "quadmc/model/rotation.hpp"

namespace quadmc::model {

StateVector step(const FlightConfig& cfg, const Factors& f, double t, const StateVector& x,
                 const Inputs& u, double dt) {
  return step(Plant(cfg), f, t, x, u, dt);
}

StateVector step(const Plant& p, const Factors& f, double t, const StateVector& x, const Inputs& u,
                 double dt) {
  const FlightConfig& cfg = p.cfg;
  const auto rhs = [&](double tt, const StateVector& xx) { return derivative(p, f, tt, xx, u); };
  StateVector xn;
  if (cfg.integrator.kind == IntegratorKind::dopri5) {
    Dopri5Options opt;
    opt.rel_tol = cfg.integrator.rel_tol;
    opt.abs_tol = cfg.integrator.abs_tol;
    xn = dopri5_integrate(rhs, t, t + dt, x, opt);
  } else {
    xn = rk4_step(rhs, t, x, dt);
  }
  normalize_attitude(xn);
  for (int k = 0; k < kRotors; ++k) {
    xn[idx::rotor_speed + k] = std::max(xn[idx::rotor_speed + k], 0.0);
  }
  return xn;
}

}  // namespace quadmc::model
