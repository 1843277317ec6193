#pragma once
// Named vehicles (docs/vehicles.md): each fills the vehicle and motor sections and the
// controller's rotor-speed limits, in quadmc's frame (body Y along the shafts, "+" rotor layout,
// rotors 1 and 3 on body X spinning about +Y). A study selects one with `vehicle.preset` (and a
// motor alone with `motor.preset`); every field given beside it overrides the preset's value.

#include <span>
#include <string>
#include <string_view>

#include "quadmc/config/params.hpp"

namespace quadmc::config {

struct VehiclePreset {
  const char* name;
  Vehicle vehicle;
  Motor motor;
  double max_rotor_speed;   // rad/s, controller.max_rotor_speed: the source's rotor speed limit
  double max_differential;  // rad/s, controller.max_differential: the paper's share of hover speed
};

// paper, crazyflie, hummingbird, px4_sih, in that order.
std::span<const VehiclePreset> vehicle_presets();
// nullptr when no preset has that name.
const VehiclePreset* find_preset(std::string_view name);
// "\"paper\", \"crazyflie\", ..." for messages.
std::string preset_names();

// BLDC constants for a vehicle whose source gives a rotor speed limit and a motor time constant
// but no motor (ours, docs/vehicles.md "Motors"): k_e = k_M put 85 % of voltage_max into back-EMF
// at speed_max (the paper's motor puts 85.4 % at its voltage-limited speed), the resistance takes
// the rest, so the steady-state speed at voltage_max is speed_max; the speed loop's pole at hover
// is -1/time_constant (a proportional gain speeds the bare motor up, a derivative gain, which acts
// as extra inertia, slows it down).
Motor matched_bldc(const Vehicle& v, double voltage_max, double speed_max, double time_constant);

}  // namespace quadmc::config
