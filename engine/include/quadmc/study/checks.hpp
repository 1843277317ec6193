#pragma once
// Checks of a study beyond the physical validity of each config (config::check): configs that
// cannot fly their scenario are errors, configs that will fly badly and parameters that cannot
// change any flight are warnings. All name the JSON pointer in the study file.

#include <string>
#include <vector>

#include "quadmc/config/json.hpp"

namespace quadmc::study {

struct Study;

// Whether the vehicle can hover and its gains can be placed (pointers under `prefix`):
//   error   the rotors cannot lift the vehicle: 4 b w_max^2 <= m g, with w_max the smaller of
//           controller.max_rotor_speed and (bldc motors) the steady-state speed at voltage_max;
//           pole placement fails for this vehicle;
//   warning hover takes more than kHoverThrustWarning of the maximum thrust (little left for
//           manoeuvres and gusts: the motors will saturate), or the manoeuvre starts after the
//           end of the scenario.
inline constexpr double kHoverThrustWarning = 0.8;
void check_flyable(const FlightConfig& cfg, std::vector<config::Issue>& errors,
                   std::vector<config::Issue>& warnings, const std::string& prefix = "");

// Largest rotor speed the vehicle can hold [rad/s] and the hover speed sqrt(m g / 4 b).
double max_rotor_speed(const FlightConfig& cfg);
double hover_rotor_speed(const FlightConfig& cfg);

// Parameters whose values cannot change any variant's flight, one warning each at
// /parameters/i/pointer saying why (e.g. a wind parameter while no variant has the wind factor,
// a bldc motor constant with ideal motors, an integrator tolerance with rk4, an explicit gain
// while gains are derived, motor.inductance always: the motor current is quasi-steady).
std::vector<config::Issue> inert_parameters(const Study& s);

}  // namespace quadmc::study
