#include "quadmc/model/wind.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadmc/model/pow.hpp"

namespace quadmc::model {
namespace {

// Speed of one gust step at time t >= s.start, starting from v0 (eq 18, one formula for rising
// and falling steps).
double step_speed(const GustStep& s, double v0, double t) {
  if (t >= s.start + s.duration) return s.peak;
  return v0 + 0.5 * (s.peak - v0) * (1.0 - std::cos(std::numbers::pi * (t - s.start) / s.duration));
}

}  // namespace

MeanWind::MeanWind(const Wind& w)
    : initial_speed_(std::clamp(w.initial_speed, 0.0, w.max_speed)),
      max_speed_(w.max_speed),
      profile_ref_altitude_(w.profile_ref_altitude),
      profile_exponent_(w.profile_exponent),
      direction_(wind_direction(w)) {
  steps_.reserve(w.gusts.size());
  for (const GustStep& g : w.gusts) {
    // V0: the speed of the chain so far at this step's start (the previous step may still be
    // moving if the steps overlap).
    const double v0 = steps_.empty()
                          ? initial_speed_
                          : std::clamp(step_speed(steps_.back().gust, steps_.back().v0, g.start),
                                       0.0, max_speed_);
    steps_.push_back({g, v0});
  }
}

double MeanWind::gust_speed(double t) const {
  // The step in force is the last one started before the first not yet started.
  const Step* active = nullptr;
  for (const Step& s : steps_) {
    if (t < s.gust.start) break;
    active = &s;
  }
  if (!active) return initial_speed_;
  return std::clamp(step_speed(active->gust, active->v0, t), 0.0, max_speed_);
}

double MeanWind::profile_factor(double y) const {
  if (y <= 0.0) return 0.0;
  return model::pow(y / profile_ref_altitude_, profile_exponent_);
}

Eigen::Vector3d MeanWind::at(double t, double y) const {
  return (gust_speed(t) * profile_factor(y)) * direction_;
}

double gust_speed(const Wind& w, double t) {
  return MeanWind(w).gust_speed(t);
}

double profile_factor(const Wind& w, double y) {
  return MeanWind(w).profile_factor(y);
}

Eigen::Vector3d wind_direction(const Wind& w) {
  return {std::cos(w.direction), 0.0, -std::sin(w.direction)};
}

Eigen::Vector3d mean_wind(const Wind& w, double t, double y) {
  return MeanWind(w).at(t, y);
}

}  // namespace quadmc::model
