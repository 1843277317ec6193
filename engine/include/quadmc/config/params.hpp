#pragma once
// Immutable parameters of one flight (MuJoCo's mjModel role). Defaults are the paper's values
// (../shared/reference/paper.json, MODEL.md section 7); a field marked "ours" is not in the paper.
// Per-run state lives in quadmc/model/state.hpp; nothing here changes during a flight.

#include <array>
#include <string>
#include <vector>

namespace quadmc {

inline constexpr int kRotors = 4;
using RotorArray = std::array<double, kRotors>;

struct Inertia {
  double Ixx = 0.081;  // kg m^2, about body X (roll)
  double Iyy = 0.081;  // kg m^2, about body Y (yaw, rotor shafts) -- as printed in the paper
  double Izz = 0.142;  // kg m^2, about body Z (pitch)
};

struct Vehicle {
  double mass = 1.0;                                // kg
  Inertia inertia;                                  // kg m^2
  double arm_length = 0.24;                         // m, centre to rotor shaft (l)
  double thrust_coeff = 53.81e-6;                   // N s^2 (b): thrust = b w^2
  double drag_torque_coeff = 1.1e-6;                // N m s^2 (d): rotor drag torque = d w^2
  double rotor_inertia = 73.9e-6;                   // kg m^2 (J_r), motor + propeller
  std::array<double, 3> drag_coeff{1.0, 1.0, 1.0};  // kg/m (A_x, A_y, A_z), body frame, eq (9)
  double gravity = 9.81;                            // m/s^2
  // Wind-exposed cylinder, eq (11)-(12) (ours: the paper gives no values).
  double body_radius = 0.3;   // m (r)
  double body_height = 0.1;   // m (h)
  double fill_lateral = 0.5;  // alpha
  double fill_base = 0.5;     // beta
};

enum class MotorModel { bldc, ideal };

struct Motor {
  MotorModel model = MotorModel::bldc;
  double resistance = 0.6;                      // ohm (R)
  double inductance = 15e-6;                    // H (L), uncertain in the sources
  double back_emf = 5.6 * 6.3e-3;               // V s/rad at the rotor (k_e, geared 5.6:1)
  double torque_constant = 0.9 * 5.6 * 6.3e-3;  // N m/A at the rotor (k_M, 90 % gear efficiency)
  double voltage_max = 12.0;                    // V (ours), voltage saturates to [0, voltage_max]
  // Per-motor speed loop of the "Rotors" block (Fig. 6): U = U_ff(w_d) + kp e + kd e_dot.
  // kp = 0.5: speed-loop pole ~ -390 1/s at hover (2.6 ms, 4x the 100 Hz control period) so
  // |lambda dt| = 0.39 at dt = 1 ms (RK4 local error ~1e-4 of the transient; kp = 1.0 would give
  // 0.75) and the quasi-steady current error lambda L/R stays ~1 % (docs/model.md).
  double speed_kp = 0.5;          // V s/rad (ours)
  double speed_kd = 0.0;          // V s^2/rad (ours)
  bool speed_feedforward = true;  // steady-state voltage for w_d (ours, see docs/model.md)
};

// One step of the systematic gust sequence, eq (18).
struct GustStep {
  double start = 0.0;     // s (t0)
  double peak = 0.0;      // m/s (V_m): speed reached at start + duration
  double duration = 1.0;  // s (d), > 0
};

struct Turbulence {
  bool enabled = false;  // ours, off in every paper case
  double w20 = 7.7;      // m/s, wind speed at 20 ft for the Dryden intensity (sigma_w = 0.1 W20)
  double min_altitude = 3.048;  // m (10 ft): floor on h so hover is defined
  double min_airspeed = 1.0;    // m/s: floor on airspeed in the Dryden time constants
};

struct Wind {
  double initial_speed = 0.5;  // m/s (V_w0), before the first step
  std::vector<GustStep> gusts{{0.0, 1.0, 7.0}, {9.0, 4.5, 5.0}, {16.0, 0.0, 2.0}, {19.0, 1.0, 5.0}};
  double max_speed = 5.0;             // m/s (V_m admissible): the gust speed never exceeds it
  double direction = 0.0;             // rad (psi_w), measured like yaw
  double profile_ref_altitude = 1.0;  // m (y0), eq (19)
  double profile_exponent = 0.1;      // p, eq (19)
  double pressure_coeff = 0.61;       // N s^2/m^4 (A_q), eq (10)
  Turbulence turbulence;
};

// Desired inertial velocity of one axis: constant + sum of amplitude*sin(frequency*t + phase).
struct Sinusoid {
  double amplitude = 0.0;  // m/s
  double frequency = 1.0;  // rad/s
  double phase = 0.0;      // rad
};
struct AxisCommand {
  double constant = 0.0;  // m/s
  std::vector<Sinusoid> sines;
};

struct Scenario {
  double duration = 25.0;       // s
  double hover_altitude = 1.0;  // m (y_d)
  double maneuver_start = 5.0;  // s: hover before, velocity tracking after
  // Paper: xi_dot_d = [sin t, 0.5, sin(t + pi/2)] in the inertial frame (Yg up).
  std::array<AxisCommand, 3> velocity{AxisCommand{0.0, {Sinusoid{1.0, 1.0, 0.0}}},
                                      AxisCommand{0.5, {}},
                                      AxisCommand{0.0, {Sinusoid{1.0, 1.0, 1.5707963267948966}}}};
  double desired_yaw = 0.0;  // rad
};

// Gains of the cascade PDD2 controller (Fig. 6). Defaults come from pole placement on the
// linearised simplified model (docs/controller.md); a study may override any of them.
struct PDD2Gains {
  double kp = 0.0;
  double kd = 0.0;
  double kdd = 0.0;
};
// How the horizontal PDD2 gets e' and e'' of the velocity error (docs/controller.md section 4).
//   raw: backward divided differences at the control rate (the paper's PDD2; amplifies
//        turbulence-driven velocity noise by ~4/T^2 at the Nyquist frequency);
//   filtered: outputs of a second-order low-pass state-variable filter
//        wf^2 / (s^2 + 2 zeta wf s + wf^2) run on the measured and the desired velocity
//        (f' and f'' = wf^2 (V - f) - 2 zeta wf f'), discretised exactly for a velocity
//        linear between updates.
enum class DerivativeKind { raw, filtered };

struct Controller {
  double rate_hz = 100.0;    // discrete update rate, zero-order hold between updates
  bool derive_gains = true;  // true: gains below are replaced by pole placement
  // Closed-loop poles (rad/s, negative real parts) used when derive_gains is true. Chosen in
  // docs/controller.md: slow enough that the voltage-limited rotor slew (~2500 rad/s^2) and the
  // 10 ms hold do not matter, fast enough to track the 1 rad/s manoeuvre within a few cm/s.
  std::array<double, 3> horizontal_poles{-3.0, -4.0, -5.0};
  // Vertical velocity loop: dw -> V_y is a single integrator, so it is a P loop with one pole
  // (docs/controller.md: derivative terms on a single integrator are unrealisable at the rate).
  double vertical_pole = -6.0;
  // Both poles of the hover altitude cascade (altitude PD around the closed vertical loop).
  std::array<double, 2> altitude_poles{-3.0, -4.0};
  std::array<double, 2> yaw_poles{-2.0, -3.0};
  PDD2Gains altitude;                            // PD: y error -> desired V_y (hover phase)
  PDD2Gains velocity_x, velocity_y, velocity_z;  // PDD2 on inertial velocity error
  PDD2Gains yaw;                                 // PD on psi error
  double max_climb_rate = 2.0;                   // m/s, limit of the altitude loop's output
  double max_differential = 60.0;                // rad/s, limit of dw_x, dw_z and the yaw split
  double max_rotor_speed = 600.0;                // rad/s, limit of each w_dk
  // Divide the collective by sqrt(cos(theta) cos(gamma)) so the vertical thrust component does
  // not drop when the vehicle tilts (ours, docs/controller.md).
  bool tilt_compensation = true;
  // Derivative estimate of the horizontal velocity loops (ours; the paper's is raw). Defaults
  // from the sampled-loop margins and the turbulence chatter, docs/controller.md section 5.
  DerivativeKind derivative = DerivativeKind::filtered;
  double derivative_cutoff = 50.0;  // rad/s (wf), filtered only
  double derivative_damping = 1.0;  // zeta, filtered only (1: critically damped, no overshoot)
};

enum class IntegratorKind { rk4, dopri5 };
struct Integrator {
  IntegratorKind kind = IntegratorKind::rk4;
  double dt = 1e-3;        // s, fixed step (rk4) or output/control sub-step (dopri5)
  double rel_tol = 1e-10;  // dopri5 only
  double abs_tol = 1e-12;  // dopri5 only
};

// Time windows of the per-run metrics (docs/metrics.md, "Windows"). They change what is measured,
// never the flight. Times are absolute (t = 0 at the start on the ground) except maneuver_skip.
// An integrator interval [t_{i-1}, t_i] is in a window when its left end is (times within
// kWindowSlack of a window start count as at it: the grid t_i = i dt carries round-off).
struct MetricWindows {
  // s: every accumulated metric (integrals, time means, max_tilt_deg, the per-update ones) counts
  // from here; 0 = the whole flight, the paper's e_k (Table I). The final-state metrics
  // (final_position_error, yaw_drift_deg) and failure_time do not depend on it.
  double window_start = 0.0;
  // s: start of the steady hover window [hover_window_start, maneuver_start) of
  // rms_altitude_error_hover and rms_position_error_hover; 3 s excludes the take-off (the climb
  // to 1 m settles within ~2 s, docs/metrics.md). 0 = the hover phase with take-off.
  double hover_window_start = 3.0;
  // s after maneuver_start: rms_velocity_error is the mean over [maneuver_start + maneuver_skip,
  // end], past the transient of the step in the desired velocity at maneuver_start. 0 = the
  // whole manoeuvre phase (numerics version 2 and before).
  double maneuver_skip = 2.0;
};
inline constexpr double kWindowSlack = 1e-9;  // s

// Model-factor switches, MODEL.md section 3. All off = the paper's simplified model (20).
struct Factors {
  bool gyro = false;           // G: rotor gyroscopic moment
  bool centripetal = false;    // C: -Omega x (mV), -Omega x (I Omega)
  bool drag = false;           // D: aerodynamic drag, eq (9)
  bool wind = false;           // W: wind force, eq (10)-(12) (+ turbulence if enabled)
  bool rotor_inertia = false;  // R: -J_r dWr/dt e_y (ours)
  bool operator==(const Factors&) const = default;
};
inline constexpr std::array<const char*, 5> kFactorNames{"gyro", "centripetal", "drag", "wind",
                                                         "rotor_inertia"};

// Everything that defines one flight except the factor switches and the random stream.
struct FlightConfig {
  Vehicle vehicle;
  Motor motor;
  Wind wind;
  Controller controller;
  Scenario scenario;
  Integrator integrator;
  MetricWindows metrics;
};

}  // namespace quadmc
