#pragma once
// Attitude conventions, MODEL.md section 1. Euler angles eta = [gamma, theta, psi] are roll about
// body X, pitch about body Z, yaw about body Y (Yg up), and the body -> inertial rotation is
// R_t = R_y(psi) R_z(theta) R_x(gamma) (eq 2). The state carries a unit quaternion q with
// R(q) = R_t (no gimbal lock); Euler angles are only computed for outputs.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadmc/model/state.hpp"

namespace quadmc::model {

// Elementary rotations of MODEL.md section 1.
Eigen::Matrix3d rot_x(double a);
Eigen::Matrix3d rot_y(double a);
Eigen::Matrix3d rot_z(double a);

// R_t = R_y(psi) R_z(theta) R_x(gamma); euler = [gamma, theta, psi].
Eigen::Matrix3d rotation_from_euler(const Eigen::Vector3d& euler);
Eigen::Quaterniond quaternion_from_euler(const Eigen::Vector3d& euler);

// Inverse of rotation_from_euler: theta = asin(R(1,0)) in [-pi/2, pi/2],
// gamma = atan2(-R(1,2), R(1,1)), psi = atan2(-R(2,0), R(0,0)), with model::atan2 (atan2.hpp,
// within 1 ulp or so; asin as an atan2), the same bits on every path.
Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& R);
Eigen::Vector3d euler_from_quaternion(const Eigen::Quaterniond& q);

// Body -> inertial rotation of the state's (possibly slightly non-unit) quaternion: Eigen's
// q.normalized().toRotationMatrix() with the division by |q| a product with 1 / |q|, as
// the lockstep kernel computes it.
Eigen::Matrix3d rotation_of(const StateVector& x);
Eigen::Matrix3d rotation_of(const Eigen::Quaterniond& q);

// Euler angle rates for this rotation order (MODEL.md section 1), for cross-checks; singular at
// theta = +-pi/2, which is why the state uses a quaternion.
Eigen::Vector3d euler_rates(const Eigen::Vector3d& euler, const Eigen::Vector3d& omega);

}  // namespace quadmc::model
