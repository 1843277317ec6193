#include "quadmc/model/wind.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace quadmc::model {
namespace {

// Speed of one gust step at time t >= s.start, starting from v0 (eq 18, one formula for rising
// and falling steps).
double step_speed(const GustStep& s, double v0, double t) {
  if (t >= s.start + s.duration) return s.peak;
  return v0 + 0.5 * (s.peak - v0) * (1.0 - std::cos(std::numbers::pi * (t - s.start) / s.duration));
}

}  // namespace

double gust_speed(const Wind& w, double t) {
  const auto clip = [&](double v) { return std::clamp(v, 0.0, w.max_speed); };
  double speed = clip(w.initial_speed);
  const GustStep* prev = nullptr;
  double prev_v0 = speed;
  for (const GustStep& s : w.gusts) {
    if (t < s.start) break;
    // V0: the speed of the chain so far at this step's start (the previous step may still be
    // moving if the steps overlap).
    const double v0 = prev ? clip(step_speed(*prev, prev_v0, s.start)) : speed;
    speed = clip(step_speed(s, v0, t));
    prev = &s;
    prev_v0 = v0;
  }
  return speed;
}

double profile_factor(const Wind& w, double y) {
  if (y <= 0.0) return 0.0;
  return std::pow(y / w.profile_ref_altitude, w.profile_exponent);
}

Eigen::Vector3d wind_direction(const Wind& w) {
  return {std::cos(w.direction), 0.0, -std::sin(w.direction)};
}

Eigen::Vector3d mean_wind(const Wind& w, double t, double y) {
  return (gust_speed(w, t) * profile_factor(w, y)) * wind_direction(w);
}

double effective_area(const Vehicle& v, const Eigen::Vector3d& n, const Eigen::Vector3d& e) {
  const double c = std::min(std::abs(n.dot(e)), 1.0);
  const double r = v.body_radius;
  return v.fill_base * std::numbers::pi * r * r * c +
         v.fill_lateral * std::numbers::pi * r * v.body_height * std::sqrt(1.0 - c * c);
}

Eigen::Vector3d wind_force_inertial(const Vehicle& v, const Wind& w, const Eigen::Vector3d& n,
                                    const Eigen::Vector3d& vw) {
  const double speed = vw.norm();
  if (speed == 0.0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d e = vw / speed;
  // A_q S_e |v|^2 e = A_q S_e |v| v.
  return (w.pressure_coeff * effective_area(v, n, e) * speed) * vw;
}

}  // namespace quadmc::model
