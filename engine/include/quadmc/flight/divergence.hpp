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

// R: the rotation of x (model::rotation_of), which the flight loop has at hand.
Verdict check_divergence(const model::StateVector& x, const Eigen::Matrix3d& R,
                         const Limits& limits);
Verdict check_divergence(const model::StateVector& x, const Limits& limits);

}  // namespace quadmc::flight
