#include "quadmc/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace quadmc::control {
namespace {

double wrap_angle(double a) {
  // To (-pi, pi]; remainder keeps it exact for angles already in range, so those skip it.
  if (std::abs(a) < std::numbers::pi) return a;
  const double r = std::remainder(a, 2.0 * std::numbers::pi);
  return r <= -std::numbers::pi ? r + 2.0 * std::numbers::pi : r;
}

double clamp(double x, double lim) {
  return std::clamp(x, -lim, lim);
}

double pdd2(const PDD2Gains& k, double e, double e_dot, double e_ddot) {
  return k.kp * e + k.kd * e_dot + k.kdd * e_ddot;
}

}  // namespace

Update update(const Gains& g, const ControllerState& s, const Measurement& m, const Reference& r,
              double t) {
  Update out;
  Channels& ch = out.channels;
  ControllerState& n = out.state;

  // Reference history: on a new segment the past desired velocities are replaced by the current
  // one, so the derivative terms see only the measured motion across the switch (no kick).
  Eigen::Vector3d vd1 = s.vd1, vd2 = s.vd2;
  const int history = s.history;
  const bool rebase = history > 0 && r.segment != s.segment;

  // Altitude loop (hover phase): PD on y_d - y, limited to the admissible climb rate.
  Eigen::Vector3d vd = r.velocity;
  if (r.hold_altitude) {
    const double e = r.altitude - m.position.y();
    const double e_dot = history >= 1 ? -(m.position.y() - s.y1) / (t - s.t1) : 0.0;
    vd.y() = clamp(g.altitude.kp * e + g.altitude.kd * e_dot, g.max_climb_rate);
  }
  ch.climb_rate_cmd = vd.y();
  if (rebase) vd1 = vd2 = vd;

  // Velocity errors and their derivative estimates (inertial frame); a derivative term is used
  // only once the history it needs exists, so the first updates do not kick.
  const Eigen::Vector3d e = vd - m.velocity_inertial;
  ch.error = e;
  if (g.derivative == DerivativeKind::filtered) {
    // Both filters start at rest on their first input (estimates zero); a re-based reference
    // restarts its filter at rest on the new law, the analogue of vd1 = vd2 = vd below.
    if (history == 0) {
      n.measured = filter_at_rest(m.velocity_inertial);
      n.desired = filter_at_rest(vd);
    } else {
      n.measured = filter_step(g.filter, s.measured, s.v1, m.velocity_inertial);
      n.desired = rebase ? filter_at_rest(vd) : filter_step(g.filter, s.desired, vd1, vd);
      ch.error_dot = n.desired.rate - n.measured.rate;
      ch.error_ddot = filter_second_derivative(g.filter, n.desired, vd) -
                      filter_second_derivative(g.filter, n.measured, m.velocity_inertial);
    }
  } else if (history >= 1) {
    const double h1 = t - s.t1;
    const Eigen::Vector3d e1 = vd1 - s.v1;
    ch.error_dot = (e - e1) / h1;
    if (history >= 2) {
      // Second divided difference on possibly uneven spacing (exact for quadratics).
      const double h2 = s.t1 - s.t2;
      const Eigen::Vector3d e2 = vd2 - s.v2;
      ch.error_ddot = 2.0 * ((e - e1) / h1 - (e1 - e2) / h2) / (h1 + h2);
    }
  }

  // Horizontal channels in the heading frame: rotate the inertial x-z errors by -psi.
  const double psi = m.euler.z();
  const double c = std::cos(psi), sn = std::sin(psi);
  auto heading_x = [&](const Eigen::Vector3d& v) { return c * v.x() - sn * v.z(); };
  auto heading_z = [&](const Eigen::Vector3d& v) { return sn * v.x() + c * v.z(); };
  ch.dw_x = clamp(
      pdd2(g.velocity_x, heading_x(ch.error), heading_x(ch.error_dot), heading_x(ch.error_ddot)),
      g.max_differential);
  ch.dw_z = clamp(
      pdd2(g.velocity_z, heading_z(ch.error), heading_z(ch.error_dot), heading_z(ch.error_ddot)),
      g.max_differential);

  // Vertical channel about the hover speed; tilt compensation keeps the vertical component of
  // thrust (proportional to w^2 cos(theta) cos(gamma)) what the linear design assumes.
  double collective =
      g.hover_speed + pdd2(g.velocity_y, e.y(), ch.error_dot.y(), ch.error_ddot.y());
  if (g.tilt_compensation) {
    const double up = std::cos(m.euler.y()) * std::cos(m.euler.x());
    collective /= std::sqrt(std::max(up, kMinTiltCosine));
  }
  ch.collective = std::clamp(collective, 0.0, g.max_rotor_speed);

  // Yaw hold: PD on the wrapped heading error.
  const double yaw_e = wrap_angle(r.yaw - psi);
  const double yaw_e_dot = history >= 1 ? wrap_angle(yaw_e - s.yaw_e1) / (t - s.t1) : 0.0;
  ch.dw_yaw = clamp(g.yaw.kp * yaw_e + g.yaw.kd * yaw_e_dot, g.max_differential);

  const double wc = ch.collective;
  const RotorArray w{wc + ch.dw_x - ch.dw_yaw, wc - ch.dw_z + ch.dw_yaw, wc - ch.dw_x - ch.dw_yaw,
                     wc + ch.dw_z + ch.dw_yaw};
  for (int k = 0; k < kRotors; ++k) {
    out.rotor_speed_cmd[k] = std::clamp(w[k], 0.0, g.max_rotor_speed);
  }

  // Shift the history.
  n.history = std::min(history + 1, 2);
  n.segment = r.segment;
  n.updates = s.updates + 1;
  n.t2 = s.t1;
  n.t1 = t;
  n.v2 = s.v1;
  n.v1 = m.velocity_inertial;
  n.vd2 = vd1;
  n.vd1 = vd;
  n.y1 = m.position.y();
  n.yaw_e1 = yaw_e;
  return out;
}

}  // namespace quadmc::control
