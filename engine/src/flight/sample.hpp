#pragma once
// The controller's measurement and the observers' per-step sample from one run's state, for the
// flight loop (lockstep/batch.cpp). Internal to the flight module.

#include <Eigen/Core>

#include "quadmc/control/controller.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/plant.hpp"

namespace quadmc::flight::detail {

// Ideal sensors at state x of rotation R.
control::Measurement measure(const model::StateVector& x, const Eigen::Matrix3d& R);
// The same with euler = model::euler_from_rotation(R) already worked out (the lockstep kernel's).
control::Measurement measure(const model::StateVector& x, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& euler);

// Fill the sample at (t, x) with the held inputs u: every field, the wind only if asked for.
// R is the rotation of x; s.state points to x; `desired` is desired_velocity(scenario, t) (the
// loop works it out once per group of runs).
void fill_sample(StepSample& s, const model::Plant& plant, bool with_wind, double t,
                 const model::StateVector& x, const Eigen::Matrix3d& R, const model::Inputs& u,
                 const Eigen::Vector3d& desired);
// The same with the motors' voltages and currents and the Euler angles already worked out:
// `motors` holds model::motor_outputs(plant.cfg, x, u), `euler` model::euler_from_rotation(R)
// (the lockstep kernel's, at its width).
void fill_sample(StepSample& s, const model::Plant& plant, bool with_wind, double t,
                 const model::StateVector& x, const Eigen::Matrix3d& R, const model::Inputs& u,
                 const Eigen::Vector3d& desired, const model::Outputs& motors,
                 const Eigen::Vector3d& euler);

}  // namespace quadmc::flight::detail
