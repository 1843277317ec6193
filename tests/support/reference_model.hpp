#pragma once
// An independent formulation of the flight model's right-hand side (MODEL.md sections 2-5), for
// tests only: Eigen vectors and matrices, the equations as MODEL.md writes them (divisions, not
// products with reciprocals; std::pow, std::clamp; no attention to the order of operations).
// The production right-hand side is the kernel (engine/src/model/lanes), written for lanes; tests
// compare the two on random states within tolerance::kReferenceModel, and the physics tests that
// pin an equation (the torque of each rotor, the wind area) test it here and through the kernel.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadmc/config/params.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/motor.hpp"
#include "quadmc/model/state.hpp"

namespace quadmc::reference {

// Motor at constant voltage U (no speed loop), quasi-steady current (MODEL.md eq 14-15).
model::MotorPoint motor_at_voltage(const Motor& m, const Vehicle& v, double w, double U);
// The bldc speed loop, its D term solved for w_dot, saturated to [0, U_max].
model::MotorPoint bldc(const Motor& m, const Vehicle& v, double w, double w_cmd);
// The ideal motor holding speed w.
model::MotorPoint ideal(const Motor& m, const Vehicle& v, double w);

// Thrust U1 = b sum w_k^2 along +Y body [N].
double total_thrust(const Vehicle& v, const RotorArray& w);
// M_rot = [U2, U4, U3]: b l (w4^2 - w2^2), d (w2^2 + w4^2 - w1^2 - w3^2), b l (w3^2 - w1^2).
Eigen::Vector3d rotor_torque(const Vehicle& v, const RotorArray& w);
// Wr = w1 - w2 + w3 - w4.
double net_rotor_speed(const RotorArray& w);
// -Omega x (J_r Wr e_y).
Eigen::Vector3d gyro_torque(const Vehicle& v, const Eigen::Vector3d& omega, double Wr);
// -J_r dWr/dt e_y.
Eigen::Vector3d rotor_accel_torque(const Vehicle& v, double Wr_dot);

// S_e for unit wind direction e and rotor axis n (inertial) [m^2] (eq 12).
double effective_area(const Vehicle& v, const Eigen::Vector3d& n, const Eigen::Vector3d& e);
// A_q S_e |v|^2 v / |v|, inertial [N] (eq 10-11).
Eigen::Vector3d wind_force_inertial(const Vehicle& v, const Wind& w, const Eigen::Vector3d& n,
                                    const Eigen::Vector3d& v_wind);

// 0.5 q (x) [0, Omega], as [qw, qx, qy, qz].
Eigen::Vector4d quaternion_derivative(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega);

// dx/dt, and the algebraic outputs when `out` is given.
model::StateVector derivative(const FlightConfig& cfg, const Factors& f, double t,
                              const model::StateVector& x, const model::Inputs& u,
                              model::Outputs* out = nullptr);

}  // namespace quadmc::reference
