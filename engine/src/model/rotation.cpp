#include "quadmc/model/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace quadmc::model {

Eigen::Matrix3d rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Eigen::Matrix3d rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Eigen::Matrix3d rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Eigen::Matrix3d rotation_from_euler(const Eigen::Vector3d& e) {
  return rot_y(e[2]) * rot_z(e[1]) * rot_x(e[0]);
}

Eigen::Quaterniond quaternion_from_euler(const Eigen::Vector3d& e) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(e[2], Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(e[1], Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(e[0], Eigen::Vector3d::UnitX());
  return q.w() < 0.0 ? Eigen::Quaterniond(-q.coeffs()) : q;
}

Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& R) {
  // R(1,0) = sin(theta), R(1,1) = cos(theta) cos(gamma), R(1,2) = -cos(theta) sin(gamma),
  // R(0,0) = cos(psi) cos(theta), R(2,0) = -sin(psi) cos(theta).
  const double theta = std::asin(std::clamp(R(1, 0), -1.0, 1.0));
  const double gamma = std::atan2(-R(1, 2), R(1, 1));
  const double psi = std::atan2(-R(2, 0), R(0, 0));
  return {gamma, theta, psi};
}

Eigen::Vector3d euler_from_quaternion(const Eigen::Quaterniond& q) {
  return euler_from_rotation(q.normalized().toRotationMatrix());
}

Eigen::Matrix3d rotation_of(const StateVector& x) {
  return attitude(x).normalized().toRotationMatrix();
}

Eigen::Vector4d quaternion_derivative(const Eigen::Quaterniond& q, const Eigen::Vector3d& w) {
  // 0.5 q (x) [0, w]: scalar -0.5 qv . w, vector 0.5 (qw w + qv x w).
  const Eigen::Vector3d qv = q.vec();
  const Eigen::Vector3d dv = 0.5 * (q.w() * w + qv.cross(w));
  return {-0.5 * qv.dot(w), dv[0], dv[1], dv[2]};
}

Eigen::Vector3d euler_rates(const Eigen::Vector3d& e, const Eigen::Vector3d& w) {
  const double cg = std::cos(e[0]), sg = std::sin(e[0]);
  const double a = cg * w[1] - sg * w[2];
  return {w[0] - std::tan(e[1]) * a, sg * w[1] + cg * w[2], a / std::cos(e[1])};
}

void normalize_attitude(StateVector& x) {
  auto q = x.segment<4>(idx::attitude);
  const double n = q.norm();
  q /= (q[0] < 0.0 ? -n : n);
}

}  // namespace quadmc::model
