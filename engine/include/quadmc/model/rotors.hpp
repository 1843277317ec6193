#pragma once
// Rotor geometry, thrust and body torques, MODEL.md section 2 (eq 7-8).
// Rotors 1 and 3 sit on body X (1 at -l, 3 at +l) and spin about +Y; rotors 2 and 4 sit on body Z
// (2 at +l, 4 at -l) and spin about -Y. Each makes thrust b w^2 along +Y and a drag torque d w^2
// on the body opposite to its spin. The layout is data so tests can derive U2, U3, U4 from
// sum r_k x F_k and the spin directions.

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

// Thrust U1 = b sum w_k^2 along +Y body [N].
double total_thrust(const Vehicle& v, const RotorArray& w);

// M_rot = [U2, U4, U3] (body X, Y, Z): U2 = b l (w4^2 - w2^2) about X (roll),
// U4 = d (w2^2 + w4^2 - w1^2 - w3^2) about Y (yaw), U3 = b l (w3^2 - w1^2) about Z (pitch).
Eigen::Vector3d rotor_torque(const Vehicle& v, const RotorArray& w);

// Net rotor speed along +Y: Wr = w1 - w2 + w3 - w4 (spin-weighted sum) [rad/s].
double net_rotor_speed(const RotorArray& w);

// Gyroscopic moment of the rotors' angular momentum h = J_r Wr e_y: M = -Omega x h
// = J_r Wr [Oz, 0, -Ox] [N m].
Eigen::Vector3d gyro_torque(const Vehicle& v, const Eigen::Vector3d& omega, double Wr);

// Reaction of accelerating the rotors (ours): -J_r dWr/dt e_y [N m].
Eigen::Vector3d rotor_accel_torque(const Vehicle& v, double Wr_dot);

// Hover speed of each rotor, w_h = sqrt(m g / (4 b)) [rad/s].
double hover_speed(const Vehicle& v);

}  // namespace quadmc::model
