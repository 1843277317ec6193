// model::step: the kernel's step at width 1 (RK4), or dopri5 over its right-hand side.
#include "quadmc/model/step.hpp"

#include "lanes/consts.hpp"
#include "lanes/scalar.hpp"

namespace quadmc::model {

StateVector step(const FlightConfig& cfg, const Factors& f, double t, const StateVector& x,
                 const Inputs& u, double dt) {
  return step(Plant(cfg), f, t, x, u, dt);
}

StateVector step(const Plant& p, const Factors& f, double t, const StateVector& x, const Inputs& u,
                 double dt) {
  const FlightConfig& cfg = p.cfg;
  const lanes::Kernel& kernel = lanes::scalar_kernel();
  lanes::Consts k{};
  lanes::set_lane(k, 0, cfg, p);
  double factors[lanes::kFactorCount];
  lanes::set_factors(factors, 0, 1, f);
  StateVector xn = x;
  double rotation[9], euler[3], motor[8], fine, velocity[3], profile;
  const double limit_sq[3] = {0.0, 0.0, 0.0};
  const double gust[3] = {p.wind.gust_speed(t), p.wind.gust_speed(t + 0.5 * dt),
                          p.wind.gust_speed(t + dt)};
  kernel.profile(k, &x[idx::position + 1], &profile);
  const lanes::StepIO io{
      xn.data(),           rotation, euler,    motor, &fine, limit_sq, u.rotor_speed_cmd.data(),
      u.turbulence.data(), factors,  &profile, gust,  t,     dt,       velocity};
  if (cfg.integrator.kind == IntegratorKind::dopri5) {
    lanes::dopri5_step(kernel, k, p.wind, cfg.integrator, io);
  } else {
    kernel.step(k, io);
  }
  return xn;
}

}  // namespace quadmc::model
