#include "quadmc/flight/scenario.hpp"

#include <cmath>

namespace quadmc::flight {

Eigen::Vector3d desired_velocity(const Scenario& s, double t) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (!maneuvering(s, t)) return v;
  for (int a = 0; a < 3; ++a) {
    double sum = s.velocity[a].constant;
    for (const Sinusoid& w : s.velocity[a].sines) {
      sum += w.amplitude * std::sin(w.frequency * t + w.phase);
    }
    v[a] = sum;
  }
  return v;
}

control::Reference reference(const Scenario& s, double t) {
  control::Reference r;
  r.hold_altitude = !maneuvering(s, t);
  r.altitude = s.hover_altitude;
  r.velocity = desired_velocity(s, t);
  r.yaw = s.desired_yaw;
  r.segment = r.hold_altitude ? 0 : 1;
  return r;
}

}  // namespace quadmc::flight
