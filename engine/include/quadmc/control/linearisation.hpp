#pragma once
// The simplified model (20) linearised about hover (docs/controller.md section 1): the small-signal
// gain of each control channel from its rotor-speed increment to the quantity it drives.
// With the mixer of quadmc/control/controller.hpp every gain is positive: a positive increment
// accelerates the vehicle along the positive axis (or turns it to positive yaw).

#include "quadmc/config/params.hpp"

namespace quadmc::control {

struct HoverLinearisation {
  double hover_speed = 0.0;  // w_h = sqrt(m g / 4 b) [rad/s]
  // d^3 V_x / dt^3 per rad/s of dw_x (heading frame): dw -> Omega_z -> theta -> -g theta.
  double k_x = 0.0;  // 4 b l w_h g / Izz
  // d^3 V_z / dt^3 per rad/s of dw_z: dw -> Omega_x -> gamma -> +g gamma.
  double k_z = 0.0;  // 4 b l w_h g / Ixx
  // d V_y / dt per rad/s of collective increment: U1 = 4 b (w_h + dw)^2 ~ m g + 8 b w_h dw.
  double k_y = 0.0;  // 8 b w_h / m
  // d^2 psi / dt^2 per rad/s of the 2-4 vs 1-3 split: U4 ~ 8 d w_h dw.
  double k_yaw = 0.0;  // 8 d w_h / Iyy
};

HoverLinearisation linearise_hover(const Vehicle& v);

}  // namespace quadmc::control
