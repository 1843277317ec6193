#pragma once
// Filtered derivatives of the velocity (docs/controller.md section 4): the second-order low-pass
// state-variable filter
//   f'' = wf^2 (x - f) - 2 zeta wf f'    (f = F(s) x, F(s) = wf^2 / (s^2 + 2 zeta wf s + wf^2))
// gives f' = s F(s) x as the derivative and f'' = s^2 F(s) x as the second derivative estimate;
// both are x's derivatives seen through F (unit gain at DC, the lag of F). It runs at the control
// rate, discretised exactly for an input linear between updates (first-order hold, so a ramp input
// is followed without the half-period ZOH delay). Three axes at once.

#include <Eigen/Core>

namespace quadmc::control {

// One step of the discretised filter: x_n = phi x_{n-1} + g0 in_{n-1} + g1 (in_n - in_{n-1}),
// state x = [f, f'].
struct DerivativeFilter {
  double cutoff = 0.0;   // rad/s (wf)
  double damping = 1.0;  // zeta
  Eigen::Matrix2d phi = Eigen::Matrix2d::Identity();
  Eigen::Vector2d g0 = Eigen::Vector2d::Zero();
  Eigen::Vector2d g1 = Eigen::Vector2d::Zero();
};

// Exact first-order-hold discretisation over `period`; throws std::invalid_argument unless
// cutoff, damping and period are finite and positive.
DerivativeFilter discretise_derivative_filter(double cutoff, double damping, double period);

// Filter state of three axes: f (filtered value) and f' (filtered rate).
struct FilterState {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();
};

// The filter at rest on `in` (f = in, f' = 0): started this way, the first estimates are zero,
// not a kick.
FilterState filter_at_rest(const Eigen::Vector3d& in);

// Advance one period: `prev` was the input at the previous update, `in` is the current one.
FilterState filter_step(const DerivativeFilter& d, const FilterState& s,
                        const Eigen::Vector3d& prev, const Eigen::Vector3d& in);

// The second-derivative estimate f'' at the current input (the filter's state equation).
Eigen::Vector3d filter_second_derivative(const DerivativeFilter& d, const FilterState& s,
                                         const Eigen::Vector3d& in);

}  // namespace quadmc::control
