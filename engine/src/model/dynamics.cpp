// The public right-hand side: the kernel at width 1 (lanes/kernel.inl), the one formulation of
// the model.
#include "quadmc/model/dynamics.hpp"

#include "lanes/consts.hpp"
#include "lanes/scalar.hpp"
#include "quadmc/model/motor.hpp"

namespace quadmc::model {

void motor_outputs(const FlightConfig& cfg, const StateVector& x, const Inputs& u, Outputs& out) {
  for (int r = 0; r < kRotors; ++r) {
    const MotorPoint p =
        motor_point(cfg.motor, cfg.vehicle, x[idx::rotor_speed + r], u.rotor_speed_cmd[r]);
    out.motor_voltage[r] = p.voltage;
    out.motor_current[r] = p.current;
  }
}

Eigen::Vector3d ambient_wind(const Plant& p, double t, const StateVector& x, const Inputs& u) {
  return p.wind.at(t, x[idx::position + 1]) + u.turbulence;
}

StateVector derivative(const FlightConfig& cfg, const Factors& f, double t, const StateVector& x,
                       const Inputs& u, Outputs* out) {
  return derivative(Plant(cfg), f, t, x, u, out);
}

StateVector derivative(const Plant& plant, const Factors& f, double t, const StateVector& x,
                       const Inputs& u, Outputs* out) {
  lanes::Consts k{};
  lanes::set_lane(k, 0, plant.cfg, plant);
  double factors[lanes::kFactorCount], outputs[idx::size];
  lanes::set_factors(factors, 0, 1, f);
  const double gust = plant.wind.gust_speed(t);
  StateVector dx;
  lanes::scalar_kernel().rhs(k, {x.data(), u.rotor_speed_cmd.data(), u.turbulence.data(), factors,
                                 &gust, dx.data(), out ? outputs : nullptr});
  if (out) {
    for (int i = 0; i < 3; ++i) {
      out->force_body[i] = outputs[i];
      out->torque_body[i] = outputs[3 + i];
      out->wind_inertial[i] = outputs[6 + i];
    }
    for (int r = 0; r < kRotors; ++r) {
      out->motor_voltage[r] = outputs[9 + r];
      out->motor_current[r] = outputs[13 + r];
    }
  }
  return dx;
}

}  // namespace quadmc::model
