#pragma once
// Divergence detection after each step: a non-finite state, a speed, body rate or distance
// beyond `Limits`, or the rotor axis (body Y) tilted beyond 90 degrees from Yg.

#include <Eigen/Core>

#include "quadmc/flight/flight.hpp"
#include "quadmc/model/state.hpp"

namespace quadmc::flight {

struct Verdict {
  Status status = Status::ok;
  const char* what = "";  // which check failed (static text, no allocation)
  double value = 0.0;     // the offending value
};

// The squared norm below which |v| is certainly within `limit` (|v|^2 < limit^2 (1 - 4 eps)
// implies |v| < limit, sqrt being correctly rounded and monotone); -inf for a negative limit,
// so nothing passes. check_divergence takes the norm only at or past it, and the lockstep
// kernel's quick pass (StepIO::fine) compares with it.
double quick_limit_sq(double limit);

// R: the rotation of x (model::rotation_of), which the flight loop has at hand.
Verdict check_divergence(const model::StateVector& x, const Eigen::Matrix3d& R,
                         const Limits& limits);
Verdict check_divergence(const model::StateVector& x, const Limits& limits);

}  // namespace quadmc::flight
