#pragma once
// Rotor geometry, thrust and body torques, MODEL.md section 2 (eq 7-8).
// Rotors 1 and 3 sit on body X (1 at -l, 3 at +l) and spin about +Y; rotors 2 and 4 sit on body Z
// (2 at +l, 4 at -l) and spin about -Y. Each makes thrust b w^2 along +Y and a drag torque d w^2
// on the body opposite to its spin. The layout is data so tests can derive U2, U3, U4 from
// sum r_k x F_k and the spin directions. The thrust and torques themselves are the kernel's
// (engine/src/model/lanes/rhs.inl, torques()); tests state them again in tests/support.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadmc/config/params.hpp"

namespace quadmc::model {

struct RotorGeometry {
  Eigen::Vector3d position;  // body frame, m
  double spin;               // +1: spins about +Y body, -1: about -Y
};

std::array<RotorGeometry, kRotors> rotor_layout(const Vehicle& v);

// Hover speed of each rotor, w_h = sqrt(m g / (4 b)) [rad/s].
double hover_speed(const Vehicle& v);

}  // namespace quadmc::model
