#include "quadmc/control/gains.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace quadmc::control {
namespace {

void require_stable(double p, const char* which, std::size_t i) {
  if (!(std::isfinite(p) && p < 0.0)) {
    throw std::invalid_argument(std::string("controller.") + which + "[" + std::to_string(i) +
                                "] = " + std::to_string(p) +
                                ": a closed-loop pole must be finite and negative (rad/s)");
  }
}

template <std::size_t N>
void require_stable(const std::array<double, N>& poles, const char* which) {
  for (std::size_t i = 0; i < N; ++i) require_stable(poles[i], which, i);
}

// Triple integrator V''' = k u with u = Kp e + Kd e' + Kdd e'': closed-loop characteristic
// polynomial s^3 + k Kdd s^2 + k Kd s + k Kp.
PDD2Gains place_triple(const std::array<double, 3>& poles, double k) {
  const auto a = monic_from_roots(poles);
  return {a[0] / k, a[1] / k, a[2] / k};
}

}  // namespace

Gains derive_gains(const Controller& c, const Vehicle& v) {
  require_stable(c.horizontal_poles, "horizontal_poles");
  require_stable(c.vertical_pole, "vertical_pole", 0);
  require_stable(c.altitude_poles, "altitude_poles");
  require_stable(c.yaw_poles, "yaw_poles");
  const HoverLinearisation h = linearise_hover(v);

  Controller given = c;
  given.derive_gains = false;
  Gains g = resolve_gains(given, v);  // limits, hover speed and period; gains replaced below

  g.velocity_x = place_triple(c.horizontal_poles, h.k_x);
  g.velocity_z = place_triple(c.horizontal_poles, h.k_z);

  // Vertical: V_y' = k_y u with u = Kp e: one pole at -k_y Kp.
  const double a = -c.vertical_pole;
  g.velocity_y = {a / h.k_y, 0.0, 0.0};

  // Altitude cascade: y' = V_y, V_y = a/(s+a) V_yd, V_yd = Kp e + Kd e' with e = y_d - y:
  // s^2 + a (1 + Kd) s + a Kp = (s - p1)(s - p2).
  const auto alt = monic_from_roots(c.altitude_poles);
  g.altitude = {alt[0] / a, alt[1] / a - 1.0, 0.0};

  // Yaw: psi'' = k_yaw u with u = Kp e + Kd e': s^2 + k Kd s + k Kp.
  const auto yaw = monic_from_roots(c.yaw_poles);
  g.yaw = {yaw[0] / h.k_yaw, yaw[1] / h.k_yaw, 0.0};
  return g;
}

Gains resolve_gains(const Controller& c, const Vehicle& v) {
  if (!(std::isfinite(c.rate_hz) && c.rate_hz > 0.0)) {
    throw std::invalid_argument("controller.rate_hz = " + std::to_string(c.rate_hz) +
                                ": the update rate must be positive (Hz)");
  }
  if (c.derive_gains) return derive_gains(c, v);
  Gains g;
  g.altitude = c.altitude;
  g.velocity_x = c.velocity_x;
  g.velocity_y = c.velocity_y;
  g.velocity_z = c.velocity_z;
  g.yaw = c.yaw;
  g.hover_speed = linearise_hover(v).hover_speed;
  g.period = 1.0 / c.rate_hz;
  g.max_climb_rate = c.max_climb_rate;
  g.max_differential = c.max_differential;
  g.max_rotor_speed = c.max_rotor_speed;
  g.tilt_compensation = c.tilt_compensation;
  g.derivative = c.derivative;
  if (c.derivative == DerivativeKind::filtered) {
    g.filter = discretise_derivative_filter(c.derivative_cutoff, c.derivative_damping, g.period);
  }
  return g;
}

}  // namespace quadmc::control
