#include "quadmc/control/linearisation.hpp"

#include <cmath>

namespace quadmc::control {

HoverLinearisation linearise_hover(const Vehicle& v) {
  HoverLinearisation h;
  const double b = v.thrust_coeff;
  const double l = v.arm_length;
  const double g = v.gravity;
  h.hover_speed = std::sqrt(v.mass * g / (4.0 * b));
  const double w = h.hover_speed;
  // A differential dw on one pair changes that pair's w^2 difference by 4 w_h dw.
  h.k_x = 4.0 * b * l * w * g / v.inertia.Izz;
  h.k_z = 4.0 * b * l * w * g / v.inertia.Ixx;
  h.k_y = 8.0 * b * w / v.mass;
  // The yaw split raises w2, w4 and lowers w1, w3: sum of w^2 changes by 8 w_h dw.
  h.k_yaw = 8.0 * v.drag_torque_coeff * w / v.inertia.Iyy;
  return h;
}

}  // namespace quadmc::control
