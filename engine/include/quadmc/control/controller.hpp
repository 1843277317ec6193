#pragma once
// The discrete cascade PDD2 controller of Fig. 6 (MODEL.md section 6, docs/controller.md).
// `update` is a pure function: (gains, previous state, measurement, reference, t) -> commanded
// rotor speeds and the next state. The caller holds the command until the next update (ZOH).
//
// Mixer (docs/controller.md section 2), with w_c the collective:
//   w_d1 = w_c + dw_x - dw_yaw      w_d3 = w_c - dw_x - dw_yaw      (pair 1-3: pitch, about Z)
//   w_d2 = w_c - dw_z + dw_yaw      w_d4 = w_c + dw_z + dw_yaw      (pair 2-4: roll, about X)
// so that dw_x > 0 gives U3 < 0, theta < 0 and x_ddot = -g theta > 0; dw_z > 0 gives U2 > 0,
// gamma > 0 and z_ddot = +g gamma > 0; dw_yaw > 0 gives U4 > 0 and psi_ddot > 0.

#include <Eigen/Core>

#include "quadmc/config/params.hpp"
#include "quadmc/control/gains.hpp"

namespace quadmc::control {

// What the controller sees (ideal sensors): inertial position and velocity, Euler angles.
struct Measurement {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();           // m, inertial
  Eigen::Vector3d velocity_inertial = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();              // gamma, theta, psi [rad]
};

// What it is asked to do at one update.
struct Reference {
  bool hold_altitude = true;  // hover phase: V_y desired comes from the altitude loop
  double altitude = 1.0;      // m, y_d (used when hold_altitude)
  // m/s, inertial desired velocity; its y component is ignored when hold_altitude.
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw = 0.0;  // rad
  // Changes when the reference switches law (hover -> manoeuvre): the reference history is then
  // re-based so the switch does not kick the derivative terms (docs/controller.md section 4).
  int segment = 0;
};

// Everything the controller remembers between updates (the difference history, the filters).
struct ControllerState {
  int history = 0;   // valid past samples (0, 1 or 2); derivatives need 1 (e_dot) or 2 (e_ddot)
  int segment = 0;   // reference segment of the previous update
  long updates = 0;  // updates done so far
  double t1 = 0.0, t2 = 0.0;  // times of the previous two updates (t1 most recent)
  Eigen::Vector3d v1 = Eigen::Vector3d::Zero(), v2 = Eigen::Vector3d::Zero();    // measured V
  Eigen::Vector3d vd1 = Eigen::Vector3d::Zero(), vd2 = Eigen::Vector3d::Zero();  // desired V
  double y1 = 0.0;                                                               // altitude at t1
  double yaw_e1 = 0.0;                                                           // yaw error at t1
  // Derivative filters (derivative == filtered) of the measured and of the desired velocity at
  // t1; the error's estimates are their differences (the filter is linear), so a re-based
  // reference restarts only its own filter.
  FilterState measured, desired;
};

// Channel outputs before mixing, for diagnostics and tests.
struct Channels {
  double climb_rate_cmd = 0.0;  // m/s, desired V_y actually used (altitude loop or reference)
  Eigen::Vector3d error = Eigen::Vector3d::Zero();       // V_d - V, inertial
  Eigen::Vector3d error_dot = Eigen::Vector3d::Zero();   // e' estimate (raw or filtered)
  Eigen::Vector3d error_ddot = Eigen::Vector3d::Zero();  // e'' estimate (raw or filtered)
  double collective = 0.0;                      // rad/s, w_c after tilt compensation and limits
  double dw_x = 0.0, dw_z = 0.0, dw_yaw = 0.0;  // rad/s, after saturation
};

struct Update {
  RotorArray rotor_speed_cmd{};  // w_d1..w_d4 [rad/s], each in [0, max_rotor_speed]
  ControllerState state;         // to pass to the next update
  Channels channels;
};

Update update(const Gains& g, const ControllerState& s, const Measurement& m, const Reference& r,
              double t);

// Cosine floor of the tilt compensation: beyond 60 degrees of tilt the collective is not raised
// further (the compensation would demand unbounded thrust near 90 degrees).
inline constexpr double kMinTiltCosine = 0.5;

}  // namespace quadmc::control
