#include "quadmc/flight/divergence.hpp"

#include <limits>

#include "quadmc/model/rotation.hpp"

namespace quadmc::flight {
namespace {

// |v| > limit, with the square root only near or past the limit: the verdict is the one of
// comparing the norm, bit for bit, at a third of the cost per step. An overflowed |v|^2 (inf,
// whose norm is inf) always takes the norm; so does a negative limit.
bool exceeds(const Eigen::Vector3d& v, double limit, double& norm) {
  if (v.squaredNorm() < quick_limit_sq(limit)) return false;
  norm = v.norm();
  return norm > limit;
}

}  // namespace

double quick_limit_sq(double limit) {
  return limit >= 0.0 ? (limit * limit) * (1.0 - 4.0 * std::numeric_limits<double>::epsilon())
                      : -std::numeric_limits<double>::infinity();
}

Verdict check_divergence(const model::StateVector& x, const Limits& limits) {
  return check_divergence(x, model::rotation_of(x), limits);
}

Verdict check_divergence(const model::StateVector& x, const Eigen::Matrix3d& R,
                         const Limits& limits) {
  if (!x.allFinite()) return {Status::diverged, "non-finite state", 0.0};
  double norm = 0.0;
  if (exceeds(model::velocity_body(x), limits.max_speed, norm))
    return {Status::diverged, "speed |V| [m/s]", norm};
  if (exceeds(model::omega_body(x), limits.max_rate, norm))
    return {Status::diverged, "body rate |Omega| [rad/s]", norm};
  if (exceeds(model::position(x), limits.max_distance, norm))
    return {Status::diverged, "distance |xi| [m]", norm};
  // Yg component of the rotor axis R_t e_y: cos(theta) cos(gamma); negative beyond 90 degrees.
  const double up = R(1, 1);
  if (up < 0.0) return {Status::tilt_exceeded, "rotor axis . Yg", up};
  return {};
}

}  // namespace quadmc::flight
