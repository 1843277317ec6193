#include "quadmc/model/rotors.hpp"

#include <cmath>

namespace quadmc::model {

std::array<RotorGeometry, kRotors> rotor_layout(const Vehicle& v) {
  const double l = v.arm_length;
  return {RotorGeometry{{-l, 0.0, 0.0}, +1.0}, RotorGeometry{{0.0, 0.0, +l}, -1.0},
          RotorGeometry{{+l, 0.0, 0.0}, +1.0}, RotorGeometry{{0.0, 0.0, -l}, -1.0}};
}

double total_thrust(const Vehicle& v, const RotorArray& w) {
  return v.thrust_coeff * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3]);
}

Eigen::Vector3d rotor_torque(const Vehicle& v, const RotorArray& w) {
  const double s1 = w[0] * w[0], s2 = w[1] * w[1], s3 = w[2] * w[2], s4 = w[3] * w[3];
  const double bl = v.thrust_coeff * v.arm_length;
  return {bl * (s4 - s2), v.drag_torque_coeff * (s2 + s4 - s1 - s3), bl * (s3 - s1)};
}

double net_rotor_speed(const RotorArray& w) {
  return w[0] - w[1] + w[2] - w[3];
}

Eigen::Vector3d gyro_torque(const Vehicle& v, const Eigen::Vector3d& omega, double Wr) {
  const double h = v.rotor_inertia * Wr;
  return {h * omega[2], 0.0, -h * omega[0]};
}

Eigen::Vector3d rotor_accel_torque(const Vehicle& v, double Wr_dot) {
  return {0.0, -v.rotor_inertia * Wr_dot, 0.0};
}

double hover_speed(const Vehicle& v) {
  return std::sqrt(v.mass * v.gravity / (4.0 * v.thrust_coeff));
}

}  // namespace quadmc::model
