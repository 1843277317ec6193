// A study's flyability and inert parameters (checks.hpp).
#include "quadmc/study/checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <utility>

#include "quadmc/control/gains.hpp"
#include "quadmc/model/motor.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::study {

using nlohmann::json;

double hover_rotor_speed(const FlightConfig& cfg) {
  const auto& v = cfg.vehicle;
  return std::sqrt(v.mass * v.gravity / (kRotors * v.thrust_coeff));
}

double max_rotor_speed(const FlightConfig& cfg) {
  double w = cfg.controller.max_rotor_speed;
  if (cfg.motor.model == MotorModel::bldc)
    w = std::min(w, model::steady_state_speed(cfg.motor, cfg.vehicle, cfg.motor.voltage_max));
  return w;
}

double slowest_motor_pole(const FlightConfig& cfg, const control::Gains& g) {
  const auto h = control::linearise_hover(cfg.vehicle);
  double a_min = 0.0;
  for (const auto& [k, K] : {std::pair{h.k_x, g.velocity_x}, std::pair{h.k_z, g.velocity_z}}) {
    const double c0 = k * K.kp, c1 = k * K.kd, c2 = k * K.kdd;
    if (!(c2 > 0.0 && c2 * c1 > c0)) return std::numeric_limits<double>::infinity();
    a_min = std::max({a_min, c1 / c2, c1 * c1 / (c2 * c1 - c0)});
  }
  return a_min;
}

namespace {

// The horizontal loops against the bldc speed loop's lag (checks.hpp: slowest_motor_pole).
void check_motor_lag(const FlightConfig& cfg, const control::Gains& g,
                     std::vector<config::Issue>& errors, std::vector<config::Issue>& warnings,
                     const std::string& prefix) {
  if (cfg.motor.model != MotorModel::bldc) return;
  const double a = -model::speed_loop_pole(cfg.motor, cfg.vehicle, hover_rotor_speed(cfg));
  const double a_min = slowest_motor_pole(cfg, g);
  const std::string what = "the motors' speed loop has its pole at -" + json(a).dump() +
                           " 1/s at hover (time constant " + json(1.0 / a).dump() +
                           " s), and the horizontal velocity loops with that lag ";
  if (!(a > a_min))
    errors.push_back({prefix + "/motor/speed_kp",
                      what + "are unstable unless it is faster than -" + json(a_min).dump() +
                          " 1/s (Hurwitz); expected faster motors (speed_kp, speed_kd) or "
                          "slower controller.horizontal_poles"});
  else if (a < kMotorLagMargin * a_min)
    warnings.push_back({prefix + "/motor/speed_kp",
                        what + "are stable only for a pole faster than -" + json(a_min).dump() +
                            " 1/s, less than " + json(kMotorLagMargin).dump() +
                            " times slower: expect overshoot, or slow the "
                            "controller.horizontal_poles"});
}

}  // namespace

void check_flyable(const FlightConfig& cfg, std::vector<config::Issue>& errors,
                   std::vector<config::Issue>& warnings, const std::string& prefix) {
  const double wh = hover_rotor_speed(cfg), wmax = max_rotor_speed(cfg);
  const bool voltage_limited =
      cfg.motor.model == MotorModel::bldc && wmax < cfg.controller.max_rotor_speed;
  const std::string limit = voltage_limited ? "the steady-state speed at motor.voltage_max = " +
                                                  json(cfg.motor.voltage_max).dump() + " V"
                                            : "controller.max_rotor_speed";
  const std::string ptr = prefix + (voltage_limited ? "/motor/voltage_max" : "/vehicle/mass");
  const double share = (wh / wmax) * (wh / wmax);  // hover thrust / maximum thrust
  if (!(wh < wmax)) {
    errors.push_back(
        {ptr, "found a vehicle that cannot hover: mass " + json(cfg.vehicle.mass).dump() +
                  " kg needs " + json(wh).dump() + " rad/s per rotor (m g = 4 b w^2), but the " +
                  "rotors reach at most " + json(wmax).dump() + " rad/s (" + limit +
                  "); expected a lighter vehicle, a larger thrust_coeff or voltage_max, or a "
                  "higher max_rotor_speed"});
    return;  // the gains would be placed around an impossible hover
  } else if (share > kHoverThrustWarning) {
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.2f", 1.0 / share);
    warnings.push_back({ptr, "hover takes " + std::to_string(int(std::lround(100 * share))) +
                                 " % of the maximum thrust (thrust-to-weight " + ratio +
                                 ", expected at least " + json(kMinThrustToWeight).dump() +
                                 "; rotors at most " + json(wmax).dump() + " rad/s, " + limit +
                                 "): manoeuvres and gusts will saturate the motors"});
  }
  try {
    const auto gains = control::resolve_gains(cfg.controller, cfg.vehicle);
    check_motor_lag(cfg, gains, errors, warnings, prefix);
  } catch (const std::exception& e) {
    errors.push_back({prefix + "/controller", std::string("gains cannot be placed: ") + e.what()});
  }
  // Principal moments of a rigid body obey the triangle inequality. A warning, not an error: the
  // paper's printed inertias are studied as given, and sensitivity.json's range crosses the bound.
  const auto& in = cfg.vehicle.inertia;
  const double I[3] = {in.Ixx, in.Iyy, in.Izz};
  const char* names[3] = {"Ixx", "Iyy", "Izz"};
  for (int i = 0; i < 3; ++i) {
    const double others = I[(i + 1) % 3] + I[(i + 2) % 3];
    if (!(I[i] > others * (1.0 + 1e-12))) continue;
    std::string msg = "found " + json(I[i]).dump() + " > ";
    msg += names[(i + 1) % 3];
    msg += " + ";
    msg += names[(i + 2) % 3];
    msg += " = " + json(others).dump() +
           " kg m^2: not the principal moments of any rigid body (each is at most the sum of the "
           "other two)";
    warnings.push_back({prefix + "/vehicle/inertia/" + names[i], msg});
  }
  if (cfg.scenario.maneuver_start >= cfg.scenario.duration)
    warnings.push_back({prefix + "/scenario/maneuver_start",
                        "found " + json(cfg.scenario.maneuver_start).dump() +
                            " s, at or after the end of the scenario (duration " +
                            json(cfg.scenario.duration).dump() + " s): the flights only hover"});
  // Metric windows that hold no interval give NaN metrics (docs/metrics.md, "Windows").
  const auto& mw = cfg.metrics;
  const double end = cfg.scenario.duration;
  const double hover_end = std::min(cfg.scenario.maneuver_start, end);
  if (mw.window_start >= end) {
    warnings.push_back({prefix + "/metrics/window_start",
                        "found " + json(mw.window_start).dump() +
                            " s, at or after the end of the flight (duration " + json(end).dump() +
                            " s): every windowed metric is NaN or 0"});
  } else if (std::max(mw.window_start, mw.hover_window_start) >= hover_end) {
    warnings.push_back({prefix + "/metrics/hover_window_start",
                        "found " + json(mw.hover_window_start).dump() +
                            " s, at or after the end of the hover phase (" +
                            json(hover_end).dump() +
                            " s): the hover window is empty, rms_altitude_error_hover and "
                            "rms_position_error_hover are NaN"});
  }
  if (mw.window_start < end && cfg.scenario.maneuver_start < end &&
      std::max(mw.window_start, cfg.scenario.maneuver_start + mw.maneuver_skip) >= end)
    warnings.push_back({prefix + "/metrics/maneuver_skip",
                        "found " + json(mw.maneuver_skip).dump() + " s after maneuver_start " +
                            json(cfg.scenario.maneuver_start).dump() +
                            " s, at or after the end of the flight (duration " + json(end).dump() +
                            " s): the manoeuvre window is empty, rms_velocity_error is NaN"});
}

namespace {

bool under(const std::string& p, const std::string& prefix) {
  return p.size() >= prefix.size() && p.compare(0, prefix.size(), prefix) == 0 &&
         (p.size() == prefix.size() || p[prefix.size()] == '/');
}

}  // namespace

std::vector<config::Issue> inert_parameters(const Study& s) {
  bool any_wind = false, any_drag = false, any_gyro = false;
  for (const auto& v : s.variants) {
    any_wind = any_wind || v.factors.wind;
    any_drag = any_drag || v.factors.drag;
    any_gyro = any_gyro || v.factors.gyro;
  }
  // A condition set in the base can still be changed by a parameter aimed at it (or at a parent).
  const auto varied = [&](const std::string& pointer) {
    return std::any_of(s.parameters.begin(), s.parameters.end(),
                       [&](const ParameterSpec& p) { return under(pointer, p.pointer); });
  };
  const auto& b = s.base;
  const bool ideal = b.motor.model == MotorModel::ideal && !varied("/motor/model");
  const bool rk4 = b.integrator.kind == IntegratorKind::rk4 && !varied("/integrator/kind");
  const bool derived = b.controller.derive_gains && !varied("/controller/derive_gains");
  const bool given = !b.controller.derive_gains && !varied("/controller/derive_gains");
  const bool calm = !b.wind.turbulence.enabled && !varied("/wind/turbulence/enabled");

  struct Rule {
    std::string prefix;
    bool inert;
    std::string why;
  };
  const std::string no_wind = "no variant has the wind factor on (add \"wind\" to /factors)";
  const std::vector<Rule> rules{
      {"/wind", !any_wind, no_wind},
      {"/vehicle/body_radius", !any_wind, no_wind},
      {"/vehicle/body_height", !any_wind, no_wind},
      {"/vehicle/fill_lateral", !any_wind, no_wind},
      {"/vehicle/fill_base", !any_wind, no_wind},
      {"/wind/turbulence/w20", calm, "turbulence is off (/base/wind/turbulence/enabled)"},
      {"/wind/turbulence/min_altitude", calm, "turbulence is off (/base/wind/turbulence/enabled)"},
      {"/wind/turbulence/min_airspeed", calm, "turbulence is off (/base/wind/turbulence/enabled)"},
      {"/vehicle/drag_coeff", !any_drag,
       "no variant has the drag factor on (add \"drag\" to /factors)"},
      {"/vehicle/rotor_inertia", ideal && !any_gyro,
       "ideal motors have no rotor dynamics and no variant has the gyro factor on"},
      {"/motor/inductance", true,
       "the motor current is quasi-steady (L/R << dt, docs/model.md): inductance is never used"},
      {"/motor/resistance", ideal, "the motors are ideal (/base/motor/model)"},
      {"/motor/back_emf", ideal, "the motors are ideal (/base/motor/model)"},
      {"/motor/torque_constant", ideal, "the motors are ideal (/base/motor/model)"},
      {"/motor/voltage_max", ideal, "the motors are ideal (/base/motor/model)"},
      {"/motor/speed_kp", ideal, "the motors are ideal (/base/motor/model)"},
      {"/motor/speed_kd", ideal, "the motors are ideal (/base/motor/model)"},
      {"/motor/speed_feedforward", ideal, "the motors are ideal (/base/motor/model)"},
      {"/integrator/rel_tol", rk4, "the integrator is rk4 (tolerances are dopri5's)"},
      {"/integrator/abs_tol", rk4, "the integrator is rk4 (tolerances are dopri5's)"},
  };
  std::vector<Rule> all = rules;
  for (const char* g : {"altitude", "velocity_x", "velocity_y", "velocity_z", "yaw"})
    all.push_back({std::string("/controller/") + g, derived,
                   "gains are derived from the poles (/base/controller/derive_gains is true)"});
  for (const char* g : {"horizontal_poles", "vertical_pole", "altitude_poles", "yaw_poles"})
    all.push_back({std::string("/controller/") + g, given,
                   "gains are given, not placed (/base/controller/derive_gains is false)"});

  std::vector<config::Issue> out;
  for (std::size_t i = 0; i < s.parameters.size(); ++i) {
    const auto& p = s.parameters[i];
    for (const auto& r : all)
      if (r.inert && under(p.pointer, r.prefix)) {
        out.push_back({"/parameters/" + std::to_string(i) + "/pointer",
                       "\"" + p.name + "\" (" + p.pointer +
                           ") cannot change any variant's flight: " + r.why +
                           "; its values are recorded but no metric depends on them"});
        break;
      }
  }
  return out;
}

}  // namespace quadmc::study
