#include "quadmc/model/rotation.hpp"

#include <algorithm>
#include <cmath>

#include "quadmc/model/atan2.hpp"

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
  // model::atan2 (atan2.hpp): the lockstep kernel computes the same bits at its width.
  const double r10 = R(1, 0), r12 = R(1, 2), r11 = R(1, 1), r20 = R(2, 0), r00 = R(0, 0);
  double gamma, theta, psi;
  euler_lanes<1>(&r10, &r12, &r11, &r20, &r00, &gamma, &theta, &psi);
  return {gamma, theta, psi};
}

Eigen::Vector3d euler_from_quaternion(const Eigen::Quaterniond& q) {
  return euler_from_rotation(rotation_of(q));
}

Eigen::Matrix3d rotation_of(const StateVector& x) {
  return rotation_of(attitude(x));
}

Eigen::Matrix3d rotation_of(const Eigen::Quaterniond& q) {
  // Eigen's q.normalized().toRotationMatrix() operation by operation, on scalars: |q|^2 in
  // Eigen's order over the coefficients [x, y, z, w], the division by |q| a product with 1 / |q|
  // (as the lockstep kernel's rotation(), so both give the same bits). Not through Eigen's packets:
  // their 16-byte load of a quaternion just stored as two doubles missed store forwarding in the
  // scalar path's hottest function (perf annotate).
  const double w0 = q.w(), x0 = q.x(), y0 = q.y(), z0 = q.z();
  const double n2 = (x0 * x0 + z0 * z0) + (y0 * y0 + w0 * w0);
  double w = w0, x = x0, y = y0, z = z0;
  if (n2 > 0.0) {
    const double s = 1.0 / std::sqrt(n2);
    w = w0 * s;
    x = x0 * s;
    y = y0 * s;
    z = z0 * s;
  }
  const double tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
  const double twx = tx * w, twy = ty * w, twz = tz * w;
  const double txx = tx * x, txy = ty * x, txz = tz * x;
  const double tyy = ty * y, tyz = tz * y, tzz = tz * z;
  Eigen::Matrix3d R;
  R << 1.0 - (tyy + tzz), txy - twz, txz + twy,  //
      txy + twz, 1.0 - (txx + tzz), tyz - twx,   //
      txz - twy, tyz + twx, 1.0 - (txx + tyy);
  return R;
}

Eigen::Vector3d euler_rates(const Eigen::Vector3d& e, const Eigen::Vector3d& w) {
  const double cg = std::cos(e[0]), sg = std::sin(e[0]);
  const double a = cg * w[1] - sg * w[2];
  return {w[0] - std::tan(e[1]) * a, sg * w[1] + cg * w[2], a / std::cos(e[1])};
}

}  // namespace quadmc::model
