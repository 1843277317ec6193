#include "quadmc/flight/divergence.hpp"

#include "quadmc/model/rotation.hpp"

namespace quadmc::flight {

Verdict check_divergence(const model::StateVector& x, const Limits& limits) {
  return check_divergence(x, model::rotation_of(x), limits);
}

Verdict check_divergence(const model::StateVector& x, const Eigen::Matrix3d& R,
                         const Limits& limits) {
  if (!x.allFinite()) return {Status::diverged, "non-finite state", 0.0};
  const double speed = model::velocity_body(x).norm();
  if (speed > limits.max_speed) return {Status::diverged, "speed |V| [m/s]", speed};
  const double rate = model::omega_body(x).norm();
  if (rate > limits.max_rate) return {Status::diverged, "body rate |Omega| [rad/s]", rate};
  const double dist = model::position(x).norm();
  if (dist > limits.max_distance) return {Status::diverged, "distance |xi| [m]", dist};
  // Yg component of the rotor axis R_t e_y: cos(theta) cos(gamma); negative beyond 90 degrees.
  const double up = R(1, 1);
  if (up < 0.0) return {Status::tilt_exceeded, "rotor axis . Yg", up};
  return {};
}

}  // namespace quadmc::flight
