#pragma once
// The flight model's right-hand side, MODEL.md sections 2-5: a pure function of the
// immutable parameters, the factor switches, time, state and the held inputs.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadmc/config/params.hpp"
#include "quadmc/model/state.hpp"

namespace quadmc::model {

// Inputs held constant over one integrator step (zero-order hold).
struct Inputs {
  RotorArray rotor_speed_cmd{};                          // w_dk from the controller [rad/s]
  Eigen::Vector3d turbulence = Eigen::Vector3d::Zero();  // V_v, inertial, added to the gust [m/s]
};

// Algebraic quantities of the model at (t, x, u), for recorders and metrics.
struct Outputs {
  RotorArray motor_voltage{};                               // V, after saturation
  RotorArray motor_current{};                               // A
  Eigen::Vector3d wind_inertial = Eigen::Vector3d::Zero();  // m/s, gust*profile + turbulence
  Eigen::Vector3d force_body = Eigen::Vector3d::Zero();     // N, total external force
  Eigen::Vector3d torque_body = Eigen::Vector3d::Zero();    // N m, total torque
};

// Only the motor and wind outputs at (t, x, u) (force_body, torque_body untouched): the same
// functions derivative() uses, without the rest of the right-hand side, for per-step recorders.
void motor_and_wind_outputs(const FlightConfig& cfg, double t, const StateVector& x,
                            const Inputs& u, Outputs& out);

// dx/dt. `out` (optional) receives the algebraic outputs at this point.
StateVector derivative(const FlightConfig& cfg, const Factors& f, double t, const StateVector& x,
                       const Inputs& u, Outputs* out = nullptr);

}  // namespace quadmc::model
