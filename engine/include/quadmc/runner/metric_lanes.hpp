#pragma once
// The metrics' per-step arithmetic (docs/metrics.md), written once for B runs side by side:
// MetricsAccumulator is its width 1, a lockstep batch's metrics its width B (metric_lanes.cpp,
// through flight::LaneObservers). Every lane performs the same IEEE operations in the same order
// at every width, so a run's metrics are the same bits whichever path flew it
// (tests/engine/runner/metric_lanes_test.cpp, and the lockstep tests of every shipped study).

#include <cstddef>
#include <memory>
#include <span>

// No Eigen here: the lanes' units built for AVX-512 include this header (Eigen refuses -mavx512f
// without -mfma, and FMA would change the bits).
namespace quadmc::flight {
class Observer;
class LaneObservers;
}  // namespace quadmc::flight

namespace quadmc::runner {

class ReferenceTrack;

// Wraps an angle difference into [-pi, pi].
double wrap_angle(double a);

namespace metric_lanes {

inline constexpr int kRotorCount = 4;  // quadmc::kRotors (metric_lanes.cpp checks)

// Doubles per row of a ReferenceTrack: t, w1..w4, position(3), v_inertial(3), euler(3).
inline constexpr std::size_t kReferenceStride = 14;

inline constexpr std::size_t kIntegrands = 15;

// Integrand slots (the order of f_prev and sum).
enum Slot : std::size_t {
  s_rotor1,
  s_rotor2,
  s_rotor3,
  s_rotor4,
  s_position_dev,
  s_velocity_dev,
  s_roll_dev,
  s_pitch_dev,
  s_yaw_dev,
  s_velocity_error,  // manoeuvre window only
  s_altitude_error,  // hover window only
  s_position_error,  // hover window only
  s_rotor_speed_sq,
  s_power,
  s_saturation,
};

// One step's signals, structure of arrays: quantity i of lane l at [i * B + l] (B = 1: a
// StepSample's own arrays).
struct Signals {
  double t = 0.0;
  const double* position = nullptr;           // [3] inertial
  const double* velocity_inertial = nullptr;  // [3]
  const double* euler = nullptr;              // [3]
  const double* rotor_speed = nullptr;        // [4]
  const double* rotor_speed_cmd = nullptr;    // [4]
  const double* motor_voltage = nullptr;      // [4]
  const double* motor_current = nullptr;      // [4]
  const double* desired_velocity = nullptr;   // [3]
  const double* cos_tilt = nullptr;           // [1] (R e_y)_y = cos(gamma) cos(theta)
  const bool* maneuvering = nullptr;          // [1]
  const int* voltage_saturated = nullptr;     // [1]
};

// Each lane's configuration, worked out once (the window starts with their slack).
template <int B>
struct Setup {
  double window_start[B] = {};    // metrics.window_start - kWindowSlack
  double hover_start[B] = {};     // metrics.hover_window_start - kWindowSlack
  double maneuver_start[B] = {};  // scenario.maneuver_start + metrics.maneuver_skip - slack
  double hover_altitude[B] = {};
  long ratio[B] = {};                       // integrator steps per control update
  const ReferenceTrack* reference[B] = {};  // null: the lane is its sample's reference
};

// What each lane has accumulated (MetricsAccumulator's members, docs in metrics.hpp).
template <int B>
struct State {
  std::size_t index[B] = {};
  double t_prev[B] = {};
  double prev_maneuvering[B] = {};  // 1 or 0
  double f_prev[kIntegrands][B] = {};
  double sum[kIntegrands][B] = {};
  double hover_time[B] = {}, maneuver_time[B] = {}, total_time[B] = {};
  double desired_position[3][B] = {}, last_position[3][B] = {}, vd_prev[3][B] = {};
  double last_yaw[B] = {};
  double min_cos_tilt[B] = {};
  long phase[B] = {}, updates[B] = {}, saturated_updates[B] = {};
  bool period_saturated[B] = {};
  double command_jump_sq[B] = {};
  double last_command[4][B] = {};
};

// cos of no tilt seen yet (a cosine is <= 1).
inline constexpr double kNoTilt = 2.0;

// cos of the tilt from the unit quaternion's x and z: (R_t e_y)_y = 1 - 2 (qx^2 + qz^2).
inline double cos_tilt(double qx, double qz) {
  return 1.0 - 2.0 * (qx * qx + qz * qz);
}

// on_start and on_step at width 1 (MetricsAccumulator's); a batch's widths go through observe.
void start(State<1>& st, const Setup<1>& c, const Signals& s);
void advance(State<1>& st, const Setup<1>& c, const Signals& s);

// Lane `from` of a into lane `to` of b.
template <int A, int C>
void copy_lane(const State<A>& a, int from, State<C>& b, int to) {
  b.index[to] = a.index[from];
  b.t_prev[to] = a.t_prev[from];
  b.prev_maneuvering[to] = a.prev_maneuvering[from];
  for (std::size_t j = 0; j < kIntegrands; ++j) {
    b.f_prev[j][to] = a.f_prev[j][from];
    b.sum[j][to] = a.sum[j][from];
  }
  b.hover_time[to] = a.hover_time[from];
  b.maneuver_time[to] = a.maneuver_time[from];
  b.total_time[to] = a.total_time[from];
  for (int i = 0; i < 3; ++i) {
    b.desired_position[i][to] = a.desired_position[i][from];
    b.last_position[i][to] = a.last_position[i][from];
    b.vd_prev[i][to] = a.vd_prev[i][from];
  }
  b.last_yaw[to] = a.last_yaw[from];
  b.min_cos_tilt[to] = a.min_cos_tilt[from];
  b.phase[to] = a.phase[from];
  b.updates[to] = a.updates[from];
  b.saturated_updates[to] = a.saturated_updates[from];
  b.period_saturated[to] = a.period_saturated[from];
  b.command_jump_sq[to] = a.command_jump_sq[from];
  for (int k = 0; k < 4; ++k) b.last_command[k][to] = a.last_command[k][from];
}
template <int A, int C>
void copy_lane(const Setup<A>& a, int from, Setup<C>& b, int to) {
  b.window_start[to] = a.window_start[from];
  b.hover_start[to] = a.hover_start[from];
  b.maneuver_start[to] = a.maneuver_start[from];
  b.hover_altitude[to] = a.hover_altitude[from];
  b.ratio[to] = a.ratio[from];
  b.reference[to] = a.reference[from];
}

// What the lanes' code reads and writes of a MetricsAccumulator (metric_lanes.cpp).
struct Access;

// The LaneObservers of a batch's MetricsAccumulators (lanes[l] one or null; a width of 1, 2, 4
// or 8, else null).
std::unique_ptr<flight::LaneObservers> observe(std::span<flight::Observer* const> lanes);

}  // namespace metric_lanes
}  // namespace quadmc::runner
