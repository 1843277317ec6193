#include "quadmc/control/derivative.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

namespace quadmc::control {

DerivativeFilter discretise_derivative_filter(double cutoff, double damping, double period) {
  auto require = [](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(std::string(what) + " = " + std::to_string(v) +
                                  ": expected a finite positive number");
    }
  };
  require(cutoff, "controller.derivative_cutoff");
  require(damping, "controller.derivative_damping");
  require(period, "control period");
  // Augmented system [x; u; r] with x' = A x + B u, u' = r / T, r' = 0 (the input's change over
  // the period): exp(M T) maps [x0; u0; u1 - u0] to x(T).
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -cutoff * cutoff;
  M(1, 1) = -2.0 * damping * cutoff;
  M(1, 2) = cutoff * cutoff;
  M(2, 3) = 1.0 / period;
  const Eigen::Matrix4d E = (M * period).exp();
  DerivativeFilter d;
  d.cutoff = cutoff;
  d.damping = damping;
  d.phi = E.topLeftCorner<2, 2>();
  d.g0 = E.block<2, 1>(0, 2);
  d.g1 = E.block<2, 1>(0, 3);
  return d;
}

FilterState filter_at_rest(const Eigen::Vector3d& in) {
  return {in, Eigen::Vector3d::Zero()};
}

FilterState filter_step(const DerivativeFilter& d, const FilterState& s,
                        const Eigen::Vector3d& prev, const Eigen::Vector3d& in) {
  const Eigen::Vector3d step = in - prev;
  FilterState n;
  n.value = d.phi(0, 0) * s.value + d.phi(0, 1) * s.rate + d.g0(0) * prev + d.g1(0) * step;
  n.rate = d.phi(1, 0) * s.value + d.phi(1, 1) * s.rate + d.g0(1) * prev + d.g1(1) * step;
  return n;
}

Eigen::Vector3d filter_second_derivative(const DerivativeFilter& d, const FilterState& s,
                                         const Eigen::Vector3d& in) {
  const double w = d.cutoff;
  return w * w * (in - s.value) - 2.0 * d.damping * w * s.rate;
}

}  // namespace quadmc::control
