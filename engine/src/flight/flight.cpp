#include "quadmc/flight/flight.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "quadmc/control/controller.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/flight/scenario.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/wind.hpp"
#include "sample.hpp"

namespace quadmc::flight {
namespace {

long integer_ratio(double ratio, const char* what) {
  const double r = std::round(ratio);
  if (!(std::isfinite(ratio) && r >= 1.0 && std::abs(ratio - r) <= 1e-9 * r)) {
    throw std::invalid_argument(std::string(what) + " = " + std::to_string(ratio) +
                                " is not a whole number of integrator steps");
  }
  return static_cast<long>(r);
}

void require_step(const FlightConfig& cfg) {
  if (!(std::isfinite(cfg.integrator.dt) && cfg.integrator.dt > 0.0)) {
    throw std::invalid_argument("integrator.dt = " + std::to_string(cfg.integrator.dt) +
                                " must be positive");
  }
}

}  // namespace

namespace detail {

control::Measurement measure(const model::StateVector& x, const Eigen::Matrix3d& R) {
  return measure(x, R, model::euler_from_rotation(R));
}

control::Measurement measure(const model::StateVector& x, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& euler) {
  control::Measurement m;
  m.position = model::position(x);
  m.velocity_inertial = R * model::velocity_body(x);
  m.euler = euler;
  return m;
}

void fill_sample(StepSample& s, const model::Plant& plant, bool with_wind, double t,
                 const model::StateVector& x, const Eigen::Matrix3d& R, const model::Inputs& u,
                 const Eigen::Vector3d& desired) {
  model::Outputs out;
  model::motor_outputs(plant.cfg, x, u, out);
  fill_sample(s, plant, with_wind, t, x, R, u, desired, out, model::euler_from_rotation(R));
}

void fill_sample(StepSample& s, const model::Plant& plant, bool with_wind, double t,
                 const model::StateVector& x, const Eigen::Matrix3d& R, const model::Inputs& u,
                 const Eigen::Vector3d& desired, const model::Outputs& out,
                 const Eigen::Vector3d& euler) {
  const FlightConfig& cfg = plant.cfg;
  s.t = t;
  s.state = &x;
  s.position = model::position(x);
  s.velocity_body = model::velocity_body(x);
  s.velocity_inertial = R * s.velocity_body;
  s.euler = euler;
  s.omega_body = model::omega_body(x);
  s.rotor_speed = model::rotor_speeds(x);
  s.rotor_speed_cmd = u.rotor_speed_cmd;
  s.motor_current = out.motor_current;
  s.motor_voltage = out.motor_voltage;
  // The ambient wind, whether or not factor W is on.
  s.wind_inertial = with_wind ? model::ambient_wind(plant, t, x, u)
                              : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  s.desired_velocity = desired;
  s.maneuvering = maneuvering(cfg.scenario, t);
  s.voltage_saturated = 0;
  for (double v : out.motor_voltage) {
    s.voltage_saturated += (v <= 0.0 || v >= cfg.motor.voltage_max) ? 1 : 0;
  }
}

}  // namespace detail

long control_ratio(const FlightConfig& cfg) {
  require_step(cfg);
  return integer_ratio(1.0 / (cfg.controller.rate_hz * cfg.integrator.dt),
                       "1 / (controller.rate_hz * integrator.dt)");
}

long scenario_steps(const FlightConfig& cfg) {
  require_step(cfg);
  return integer_ratio(cfg.scenario.duration / cfg.integrator.dt,
                       "scenario.duration / integrator.dt");
}

Outcome fly(const FlightConfig& cfg, const Factors& factors, const random::Stream* turbulence,
            std::span<Observer* const> observers, const Limits& limits) {
  const LockstepRun run{factors, observers, limits};
  return fly_lockstep(cfg, std::span<const LockstepRun>(&run, 1), turbulence, Simd::scalar, 1)[0];
}

}  // namespace quadmc::flight
