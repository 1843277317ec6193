#pragma once
// Checks of a study beyond the physical validity of each config (config::check): configs that
// cannot fly their scenario are errors, configs that will fly badly and parameters that cannot
// change any flight are warnings. All name the JSON pointer in the study file.

#include <string>
#include <vector>

#include "quadmc/config/json.hpp"
#include "quadmc/control/gains.hpp"

namespace quadmc::study {

struct Study;

// Whether the vehicle can hover and its gains can be placed (pointers under `prefix`):
//   error   the rotors cannot lift the vehicle: 4 b w_max^2 <= m g, with w_max the smaller of
//           controller.max_rotor_speed and (bldc motors) the steady-state speed at voltage_max;
//           pole placement fails for this vehicle;
//   warning the maximum thrust is less than kMinThrustToWeight times the weight (hover takes
//           more than 1/1.5 = 67 % of it: little is left for manoeuvres and gusts, the motors
//           will saturate), or the manoeuvre starts after the end of the scenario.
inline constexpr double kMinThrustToWeight = 1.5;
inline constexpr double kHoverThrustWarning = 1.0 / kMinThrustToWeight;
void check_flyable(const FlightConfig& cfg, std::vector<config::Issue>& errors,
                   std::vector<config::Issue>& warnings, const std::string& prefix = "");

// The horizontal velocity loops assume rotors that follow their command at once
// (docs/controller.md). With the bldc speed loop as a first-order lag a / (s + a) at hover, a
// loop's characteristic polynomial is s^4 + a s^3 + a c2 s^2 + a c1 s + a c0 (c = k K: the
// placed polynomial), stable (Hurwitz) only for a > max(c1 / c2, c1^2 / (c2 c1 - c0)); this
// returns that bound [1/s] over the x and z loops (infinity if no lag is stable). check_flyable
// refuses bldc motors whose hover pole is not faster, and warns when it is less than
// kMotorLagMargin times faster (the sampling and the derivative filter cost more margin).
inline constexpr double kMotorLagMargin = 2.0;
double slowest_motor_pole(const FlightConfig& cfg, const control::Gains& g);

// Largest rotor speed the vehicle can hold [rad/s] and the hover speed sqrt(m g / 4 b).
double max_rotor_speed(const FlightConfig& cfg);
double hover_rotor_speed(const FlightConfig& cfg);

// Parameters whose values cannot change any variant's flight, one warning each at
// /parameters/i/pointer saying why (e.g. a wind parameter while no variant has the wind factor,
// a bldc motor constant with ideal motors, an integrator tolerance with rk4, an explicit gain
// while gains are derived, motor.inductance always: the motor current is quasi-steady).
std::vector<config::Issue> inert_parameters(const Study& s);

}  // namespace quadmc::study
