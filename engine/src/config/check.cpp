// Physical validity of a FlightConfig (json.hpp: check).
#include <cmath>
#include <string>
#include <vector>

#include "quadmc/config/json.hpp"

namespace quadmc::config {

using nlohmann::json;

namespace {

// Collects issues; the same shape as the reader's context.
struct Context {
  std::vector<Issue>& issues;
  void add(std::string ptr, std::string msg) { issues.push_back({std::move(ptr), std::move(msg)}); }
};

}  // namespace

void check(const FlightConfig& cfg, std::vector<Issue>& issues, const std::string& prefix) {
  Context c{issues};
  auto positive = [&](const std::string& ptr, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      c.add(prefix + ptr, "found " + json(v).dump() + ", expected a finite number > 0");
  };
  auto non_negative = [&](const std::string& ptr, double v) {
    if (!(v >= 0.0) || !std::isfinite(v))
      c.add(prefix + ptr, "found " + json(v).dump() + ", expected a finite number >= 0");
  };
  const auto& v = cfg.vehicle;
  positive("/vehicle/mass", v.mass);
  positive("/vehicle/inertia/Ixx", v.inertia.Ixx);
  positive("/vehicle/inertia/Iyy", v.inertia.Iyy);
  positive("/vehicle/inertia/Izz", v.inertia.Izz);
  positive("/vehicle/arm_length", v.arm_length);
  positive("/vehicle/thrust_coeff", v.thrust_coeff);
  non_negative("/vehicle/drag_torque_coeff", v.drag_torque_coeff);
  non_negative("/vehicle/rotor_inertia", v.rotor_inertia);
  for (int i = 0; i < 3; ++i)
    non_negative("/vehicle/drag_coeff/" + std::to_string(i), v.drag_coeff[i]);
  // Gravity 0 leaves nothing to hover against: the hover rotor speed is 0 and the gains degenerate.
  positive("/vehicle/gravity", v.gravity);
  auto fraction = [&](const std::string& ptr, double x) {
    if (!(x >= 0.0 && x <= 1.0))
      c.add(prefix + ptr, "found " + json(x).dump() + ", expected a fraction in [0, 1]");
  };
  fraction("/vehicle/fill_lateral", v.fill_lateral);
  fraction("/vehicle/fill_base", v.fill_base);
  non_negative("/vehicle/body_radius", v.body_radius);
  non_negative("/vehicle/body_height", v.body_height);
  const auto& m = cfg.motor;
  positive("/motor/resistance", m.resistance);
  positive("/motor/inductance", m.inductance);
  positive("/motor/back_emf", m.back_emf);
  positive("/motor/torque_constant", m.torque_constant);
  positive("/motor/voltage_max", m.voltage_max);
  const auto& w = cfg.wind;
  non_negative("/wind/initial_speed", w.initial_speed);
  for (std::size_t i = 0; i < w.gusts.size(); ++i) {
    const std::string g = "/wind/gusts/" + std::to_string(i);
    positive(g + "/duration", w.gusts[i].duration);
    non_negative(g + "/peak", w.gusts[i].peak);
    // eq (18) chains each step from the speed before it: steps must come in time order.
    if (i > 0 && w.gusts[i].start < w.gusts[i - 1].start)
      c.add(prefix + g + "/start", "found " + json(w.gusts[i].start).dump() +
                                       ", expected a start no earlier than the previous step's " +
                                       json(w.gusts[i - 1].start).dump() + " s");
  }
  non_negative("/wind/max_speed", w.max_speed);
  positive("/wind/profile_ref_altitude", w.profile_ref_altitude);
  positive("/wind/turbulence/min_altitude", w.turbulence.min_altitude);
  positive("/wind/turbulence/min_airspeed", w.turbulence.min_airspeed);
  positive("/scenario/duration", cfg.scenario.duration);
  // The vehicle starts on the ground at altitude 0: a hover at or below it never takes off.
  positive("/scenario/hover_altitude", cfg.scenario.hover_altitude);
  non_negative("/scenario/maneuver_start", cfg.scenario.maneuver_start);
  non_negative("/wind/profile_exponent", w.profile_exponent);
  non_negative("/wind/pressure_coeff", w.pressure_coeff);
  non_negative("/wind/turbulence/w20", w.turbulence.w20);
  positive("/controller/max_climb_rate", cfg.controller.max_climb_rate);
  non_negative("/controller/max_differential", cfg.controller.max_differential);
  // Pole placement needs stable, finite closed-loop poles (only used when gains are derived).
  if (cfg.controller.derive_gains) {
    auto poles = [&](const std::string& ptr, const double* p, std::size_t n) {
      for (std::size_t i = 0; i < n; ++i) {
        if (p[i] < 0.0 && std::isfinite(p[i])) continue;
        std::string where = prefix;
        where += ptr;
        if (n > 1) {
          where += '/';
          where += std::to_string(i);
        }
        c.add(where, "found " + json(p[i]).dump() +
                         ", expected a finite negative closed-loop pole in rad/s (a pole >= 0 is "
                         "an unstable or marginal loop)");
      }
    };
    const auto& k = cfg.controller;
    poles("/controller/horizontal_poles", k.horizontal_poles.data(), k.horizontal_poles.size());
    poles("/controller/vertical_pole", &k.vertical_pole, 1);
    poles("/controller/altitude_poles", k.altitude_poles.data(), k.altitude_poles.size());
    poles("/controller/yaw_poles", k.yaw_poles.data(), k.yaw_poles.size());
  }
  positive("/controller/rate_hz", cfg.controller.rate_hz);
  positive("/controller/max_rotor_speed", cfg.controller.max_rotor_speed);
  positive("/controller/derivative_cutoff", cfg.controller.derivative_cutoff);
  positive("/controller/derivative_damping", cfg.controller.derivative_damping);
  non_negative("/metrics/window_start", cfg.metrics.window_start);
  non_negative("/metrics/hover_window_start", cfg.metrics.hover_window_start);
  non_negative("/metrics/maneuver_skip", cfg.metrics.maneuver_skip);
  const auto& in = cfg.integrator;
  positive("/integrator/dt", in.dt);
  positive("/integrator/rel_tol", in.rel_tol);
  positive("/integrator/abs_tol", in.abs_tol);
  if (in.dt > 0.0 && cfg.controller.rate_hz > 0.0 && std::isfinite(in.dt)) {
    const double period = 1.0 / cfg.controller.rate_hz;
    const double ratio = period / in.dt;
    if (in.dt > period * (1.0 + 1e-12)) {
      c.add(prefix + "/integrator/dt",
            "found " + json(in.dt).dump() +
                ", expected a step no longer than the control period 1/" +
                "rate_hz = " + json(period).dump() + " s");
    } else if (std::fabs(ratio - std::round(ratio)) > 1e-9 * ratio) {
      c.add(prefix + "/integrator/dt",
            "found " + json(in.dt).dump() + ", expected the control period " + json(period).dump() +
                " s to be an integer multiple of the step (ratio is " + json(ratio).dump() + ")");
    }
  }
}

}  // namespace quadmc::config
