#pragma once
// The flight scenario as the controller sees it (MODEL.md section 7): hover at y_d until
// maneuver_start, then a desired inertial velocity per axis = constant + sum of sinusoids of
// absolute time t (the paper's xi_dot_d = [sin t, 0.5, sin(t + pi/2)] from t = 5 s).

#include <Eigen/Core>

#include "quadmc/config/params.hpp"
#include "quadmc/control/controller.hpp"

namespace quadmc::flight {

// True from maneuver_start on (the hover phase ends).
inline bool maneuvering(const Scenario& s, double t) {
  return t >= s.maneuver_start;
}

// The scenario's desired inertial velocity at t: zero in the hover phase, then each axis'
// constant + sum amplitude sin(frequency t + phase) [m/s].
Eigen::Vector3d desired_velocity(const Scenario& s, double t);

// The controller's reference at t: hover phase (segment 0) holds the altitude and yaw with zero
// horizontal velocity; the manoeuvre (segment 1) tracks desired_velocity.
control::Reference reference(const Scenario& s, double t);

}  // namespace quadmc::flight
