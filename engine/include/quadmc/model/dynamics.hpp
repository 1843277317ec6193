#pragma once
// The flight model's right-hand side, MODEL.md sections 2-5: a pure function of the
// immutable parameters, the factor switches, time, state and the held inputs.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadmc/config/params.hpp"
#include "quadmc/model/plant.hpp"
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

// Only some outputs at (t, x, u), with the same functions derivative() uses and without the rest
// of the right-hand side, for per-step recorders: the motors' voltages and currents, and the
// ambient wind (gust * profile + turbulence).
void motor_outputs(const FlightConfig& cfg, const StateVector& x, const Inputs& u, Outputs& out);
Eigen::Vector3d ambient_wind(const Plant& p, double t, const StateVector& x, const Inputs& u);

// dx/dt. `out` (optional) receives the algebraic outputs at this point.
StateVector derivative(const Plant& p, const Factors& f, double t, const StateVector& x,
                       const Inputs& u, Outputs* out = nullptr);
// The same, working out the plant's constants on every call (for tests and one-off use).
StateVector derivative(const FlightConfig& cfg, const Factors& f, double t, const StateVector& x,
                       const Inputs& u, Outputs* out = nullptr);

}  // namespace quadmc::model
