#pragma once
// Per-run continuous state of one flight (MuJoCo's mjData role), as one flat fixed-size vector
// so the integrator is generic and several flights can later advance in lockstep (SoA/SIMD).
// Layout (MODEL.md section 1):
//   position     xi = [x, y, z]      inertial frame, Yg up                  [m]
//   velocity     V  = [Vx, Vy, Vz]   body frame                             [m/s]
//   attitude     q  = [qw, qx, qy, qz] unit quaternion, body -> inertial (R_t)
//   omega        Omega = [Ox, Oy, Oz] body rates                            [rad/s]
//   rotor speed  w1..w4 >= 0                                                [rad/s]
// Motor currents are algebraic (quasi-steady, L/R << dt; see docs/model.md) and are outputs,
// not state.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadmc/config/params.hpp"

namespace quadmc::model {

namespace idx {
inline constexpr int position = 0;
inline constexpr int velocity = 3;
inline constexpr int attitude = 6;  // qw, qx, qy, qz
inline constexpr int omega = 10;
inline constexpr int rotor_speed = 13;
inline constexpr int size = 17;
}  // namespace idx

using StateVector = Eigen::Matrix<double, idx::size, 1>;

inline Eigen::Vector3d position(const StateVector& x) {
  return x.segment<3>(idx::position);
}
inline Eigen::Vector3d velocity_body(const StateVector& x) {
  return x.segment<3>(idx::velocity);
}
inline Eigen::Vector3d omega_body(const StateVector& x) {
  return x.segment<3>(idx::omega);
}
inline Eigen::Quaterniond attitude(const StateVector& x) {
  return Eigen::Quaterniond(x[idx::attitude], x[idx::attitude + 1], x[idx::attitude + 2],
                            x[idx::attitude + 3]);
}
inline RotorArray rotor_speeds(const StateVector& x) {
  return {x[idx::rotor_speed], x[idx::rotor_speed + 1], x[idx::rotor_speed + 2],
          x[idx::rotor_speed + 3]};
}

// At rest on the ground at the origin, level, rotors stopped (MODEL.md section 7).
inline StateVector initial_state() {
  StateVector x = StateVector::Zero();
  x[idx::attitude] = 1.0;
  return x;
}

}  // namespace quadmc::model
