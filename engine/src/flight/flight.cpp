#include "quadmc/flight/flight.hpp"

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include "quadmc/control/controller.hpp"
#include "quadmc/flight/divergence.hpp"
#include "quadmc/flight/ground.hpp"
#include "quadmc/flight/scenario.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/motor.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/step.hpp"
#include "quadmc/model/turbulence.hpp"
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

std::string failure_message(const Verdict& v, double t) {
  return std::string(v.what) + " = " + std::to_string(v.value) + " at t = " + std::to_string(t) +
         " s";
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

Outcome fly(const FlightConfig& cfg, const Factors& factors, random::Stream* turbulence,
            std::span<Observer* const> observers, const Limits& limits) {
  Outcome outcome;
  double t = 0.0;
  try {
    const control::Gains gains = control::resolve_gains(cfg.controller, cfg.vehicle);
    const long ratio = control_ratio(cfg);
    const long n_steps = scenario_steps(cfg);
    const double dt = cfg.integrator.dt;
    const bool turbulent = cfg.wind.turbulence.enabled;
    if (turbulent && turbulence == nullptr) {
      throw std::invalid_argument("wind.turbulence.enabled but no turbulence stream was given");
    }

    const model::Plant plant(cfg);
    bool with_wind = false;
    for (const Observer* o : observers) with_wind = with_wind || o->reads_wind();

    model::StateVector x = model::initial_state();
    Eigen::Matrix3d R = model::rotation_of(x);  // kept in step with x's attitude
    model::Inputs u;
    control::ControllerState cs;
    GroundState ground;
    ground.rest_pose = x;
    model::turbulence::State ts;
    model::turbulence::AltitudeScales altitude_scales;
    if (turbulent) ts = model::turbulence::stationary_start(*turbulence);

    StepSample sample;
    if (!observers.empty()) {
      detail::fill_sample(sample, plant, with_wind, t, x, R, u, desired_velocity(cfg.scenario, t));
      for (Observer* o : observers) o->on_start(sample);
    }

    for (long n = 0; n < n_steps; ++n) {
      t = static_cast<double>(n) * dt;
      if (n % ratio == 0) {
        const control::Update up =
            control::update(gains, cs, detail::measure(x, R), reference(cfg.scenario, t), t);
        cs = up.state;
        u.rotor_speed_cmd = up.rotor_speed_cmd;
        model::follow_command(cfg.motor, u.rotor_speed_cmd, x);
      }
      if (turbulent) {
        // Held over the step; the same draws in every variant (see flight.hpp).
        const double y = x[model::idx::position + 1];
        const Eigen::Vector3d v_rel = R * model::velocity_body(x) - plant.wind.at(t, y);
        const model::turbulence::Scales sc =
            model::turbulence::scales(cfg.wind.turbulence, y, v_rel.norm(), altitude_scales);
        ts = model::turbulence::step(ts, sc, dt, *turbulence);
        u.turbulence = model::turbulence::inertial(ts, sc, plant.wind.direction());
      }

      x = model::step(plant, factors, t, x, u, dt);
      t = static_cast<double>(n + 1) * dt;
      outcome.steps = n + 1;

      const Contact contact = apply_ground_contact(ground, x);
      R = model::rotation_of(x);
      Verdict verdict = check_divergence(x, R, limits);
      if (verdict.status == Status::ok && contact == Contact::touched_down) {
        verdict = {Status::crashed, "altitude after lift-off [m]", x[model::idx::position + 1]};
      }

      if (!observers.empty()) {
        detail::fill_sample(sample, plant, with_wind, t, x, R, u,
                            desired_velocity(cfg.scenario, t));
        for (Observer* o : observers) o->on_step(sample);
      }
      if (verdict.status != Status::ok) {
        outcome.status = verdict.status;
        outcome.message = failure_message(verdict, t);
        break;
      }
      if (limits.should_stop && limits.check_every > 0 && (n + 1) % limits.check_every == 0 &&
          limits.should_stop(limits.stop_ctx)) {
        outcome.status = Status::timeout;
        outcome.message = "stopped by the caller's limit at t = " + std::to_string(t) + " s";
        break;
      }
    }
    // A vehicle still resting on the ground at the end flew nothing: not "ok".
    if (outcome.status == Status::ok && ground.on_ground) {
      outcome.status = Status::grounded;
      outcome.message =
          "never left the ground in " + std::to_string(t) + " s (thrust never exceeded the weight)";
    }
  } catch (const std::exception& e) {
    outcome.status = Status::error;
    outcome.message = std::string(e.what()) + " (at t = " + std::to_string(t) + " s)";
  } catch (...) {
    outcome.status = Status::error;
    outcome.message = "unknown exception (at t = " + std::to_string(t) + " s)";
  }
  outcome.end_time = t;
  try {
    for (Observer* o : observers) o->on_finish(outcome);
  } catch (const std::exception& e) {
    outcome.status = Status::error;
    outcome.message = std::string("observer on_finish: ") + e.what();
  } catch (...) {
    outcome.status = Status::error;
    outcome.message = "observer on_finish: unknown exception";
  }
  return outcome;
}

}  // namespace quadmc::flight
