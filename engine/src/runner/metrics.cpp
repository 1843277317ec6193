#include "quadmc/runner/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace quadmc::runner {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / std::numbers::pi;
}  // namespace

const std::vector<io::MetricSpec>& metric_specs() {
  static const std::vector<io::MetricSpec> specs = [] {
    std::vector<io::MetricSpec> v(kMetricCount);
    const char* rule = " (trapezoid rule on the integrator grid)";
    for (int k = 0; k < 4; ++k) {
      const auto n = std::to_string(k + 1);
      v[e_rotor1 + k] = {"e_rotor" + n, "rad^2/s",
                         "integral over the flight of (w" + n + "_reference - w" + n +
                             ")^2 dt, the Table I metric against the sample's reference variant" +
                             rule};
    }
    v[int_sq_position_dev] = {"int_sq_position_dev", "m^2 s",
                              std::string("integral of |xi - xi_reference|^2 dt, inertial "
                                          "position") +
                                  rule};
    v[int_sq_velocity_dev] = {
        "int_sq_velocity_dev", "m^2/s",
        std::string("integral of |v - v_reference|^2 dt, inertial velocity") + rule};
    v[int_sq_roll_dev] = {"int_sq_roll_dev", "rad^2 s",
                          std::string("integral of (gamma - gamma_reference)^2 dt") + rule};
    v[int_sq_pitch_dev] = {"int_sq_pitch_dev", "rad^2 s",
                           std::string("integral of (theta - theta_reference)^2 dt") + rule};
    v[int_sq_yaw_dev] = {"int_sq_yaw_dev", "rad^2 s",
                         std::string("integral of wrap(psi - psi_reference)^2 dt, the "
                                     "difference wrapped into [-pi, pi]") +
                             rule};
    v[rms_velocity_error] = {"rms_velocity_error", "m/s",
                             std::string("sqrt of the time mean over the manoeuvre window "
                                         "(t >= maneuver_start + metrics.maneuver_skip) of "
                                         "|v_desired - v|^2, inertial") +
                                 rule};
    v[rms_altitude_error_hover] = {"rms_altitude_error_hover", "m",
                                   std::string("sqrt of the time mean over the hover window "
                                               "(metrics.hover_window_start <= t < "
                                               "maneuver_start) of (y - hover_altitude)^2") +
                                       rule};
    v[rms_position_error_hover] = {"rms_position_error_hover", "m",
                                   std::string("sqrt of the time mean over the hover window "
                                               "(metrics.hover_window_start <= t < "
                                               "maneuver_start) of |xi - (0, hover_altitude, "
                                               "0)|^2, inertial position") +
                                       rule};
    v[final_position_error] = {"final_position_error", "m",
                               "|xi(t_end) - xi_desired(t_end)|, xi_desired = (0, hover_altitude, "
                               "0) + integral of v_desired over the manoeuvre phase (trapezoid "
                               "rule on the integrator grid)"};
    v[max_tilt_deg] = {"max_tilt_deg", "deg",
                       "largest angle between the rotor axis (body Y) and the vertical, "
                       "acos(cos(gamma) cos(theta)), over the integrator steps of the window"};
    v[yaw_drift_deg] = {"yaw_drift_deg", "deg",
                        "wrap(psi(t_end) - desired_yaw), signed, at the end of the flight"};
    v[int_rotor_speed_sq] = {"int_rotor_speed_sq", "rad^2/s",
                             std::string("integral of sum_k w_k^2 dt") + rule};
    v[energy_J] = {"energy_J", "J",
                   std::string("electrical energy into the four motors, integral of "
                               "sum_k U_k i_k dt (negative power, regeneration, counts)") +
                       rule};
    v[saturation_fraction] = {"saturation_fraction", "1",
                              std::string("time mean of (motors at a voltage limit)/4") + rule};
    v[command_chatter] = {
        "command_chatter", "rad/s",
        "RMS over the control updates after the first and the four rotors of the change of the "
        "commanded rotor speed w_dk from one update to the next"};
    v[saturated_update_fraction] = {
        "saturated_update_fraction", "1",
        "fraction of the control periods (update to next update) in which any motor is at a "
        "voltage limit at one of the integrator steps"};
    v[failure_time] = {"failure_time", "s",
                       "time at which a failed flight stopped; NaN for a flight with status ok"};
    return v;
  }();
  return specs;
}

std::size_t metric_by_name(const std::string& name) {
  const auto& specs = metric_specs();
  std::string known;
  for (std::size_t m = 0; m < specs.size(); ++m) {
    if (specs[m].name == name) return m;
    known += (m ? ", " : "") + specs[m].name;
  }
  throw std::invalid_argument("unknown metric '" + name + "' (known: " + known + ")");
}

double wrap_angle(double a) {
  // remainder is exact, so an angle already inside (-pi, pi) is its own result: skip the libm
  // call (2 % of a turbulent run, docs/performance.md) without changing a bit.
  if (std::abs(a) < std::numbers::pi) return a;
  return std::remainder(a, 2.0 * std::numbers::pi);
}

namespace {
// cos of the tilt = vertical component of the rotor axis, (R_t e_y)_y = cos(gamma) cos(theta);
// from the unit quaternion when the state is at hand (no trigonometry per step).
double cos_tilt(const flight::StepSample& s) {
  if (s.state) {
    const auto& x = *s.state;
    return metric_lanes::cos_tilt(x[model::idx::attitude + 1], x[model::idx::attitude + 3]);
  }
  return std::cos(s.euler.x()) * std::cos(s.euler.y());
}

// A sample as width-1 lanes, its cos_tilt worked out into `tilt`.
metric_lanes::Signals signals(const flight::StepSample& s, double& tilt) {
  tilt = cos_tilt(s);
  metric_lanes::Signals g;
  g.t = s.t;
  g.position = s.position.data();
  g.velocity_inertial = s.velocity_inertial.data();
  g.euler = s.euler.data();
  g.rotor_speed = s.rotor_speed.data();
  g.rotor_speed_cmd = s.rotor_speed_cmd.data();
  g.motor_voltage = s.motor_voltage.data();
  g.motor_current = s.motor_current.data();
  g.desired_velocity = s.desired_velocity.data();
  g.cos_tilt = &tilt;
  g.maneuvering = &s.maneuvering;
  g.voltage_saturated = &s.voltage_saturated;
  return g;
}

// The key of MetricsAccumulator's kind (its address).
constexpr char kLaneKind = 0;
}  // namespace

void ReferenceTrack::push(const flight::StepSample& s) {
  const double row[kStride] = {s.t,
                               s.rotor_speed[0],
                               s.rotor_speed[1],
                               s.rotor_speed[2],
                               s.rotor_speed[3],
                               s.position.x(),
                               s.position.y(),
                               s.position.z(),
                               s.velocity_inertial.x(),
                               s.velocity_inertial.y(),
                               s.velocity_inertial.z(),
                               s.euler.x(),
                               s.euler.y(),
                               s.euler.z()};
  data_.insert(data_.end(), row, row + kStride);
}

MetricsAccumulator::MetricsAccumulator(const FlightConfig& cfg, const ReferenceTrack* reference)
    : cfg_(cfg) {
  const auto& w = cfg.metrics;
  setup_.window_start[0] = w.window_start - kWindowSlack;
  setup_.hover_start[0] = w.hover_window_start - kWindowSlack;
  setup_.maneuver_start[0] = cfg.scenario.maneuver_start + w.maneuver_skip - kWindowSlack;
  setup_.hover_altitude[0] = cfg.scenario.hover_altitude;
  setup_.ratio[0] = 1;
  setup_.reference[0] = reference;
}

void MetricsAccumulator::on_start(const flight::StepSample& s) {
  // The flight checked the ratio before starting; a config it rejects never gets here.
  setup_.ratio[0] = flight::control_ratio(cfg_);
  double tilt;
  metric_lanes::start(state_, setup_, signals(s, tilt));
}

void MetricsAccumulator::on_step(const flight::StepSample& s) {
  double tilt;
  metric_lanes::advance(state_, setup_, signals(s, tilt));
}

const void* MetricsAccumulator::lane_kind() const {
  return &kLaneKind;
}

std::unique_ptr<flight::LaneObservers> MetricsAccumulator::observe_lanes(
    std::span<flight::Observer* const> lanes) const {
  return metric_lanes::observe(lanes);
}

MetricValues MetricsAccumulator::finish(const flight::Outcome& own,
                                        flight::Status reference_status) const {
  using namespace metric_lanes;
  const State<1>& st = state_;
  const ReferenceTrack* ref = setup_.reference[0];
  MetricValues m;
  const bool ok = own.status == flight::Status::ok;
  const bool differences = ok && reference_status == flight::Status::ok;
  if (differences && ref && st.index[0] + 1 != ref->size())
    throw std::logic_error("a variant flew " + std::to_string(st.index[0] + 1) +
                           " steps but its reference " + std::to_string(ref->size()));
  for (std::size_t j = s_rotor1; j <= s_yaw_dev; ++j) m[j] = differences ? st.sum[j][0] : kNaN;
  m[rms_velocity_error] = std::sqrt(st.sum[s_velocity_error][0] / st.maneuver_time[0]);
  m[rms_altitude_error_hover] = std::sqrt(st.sum[s_altitude_error][0] / st.hover_time[0]);
  m[rms_position_error_hover] = std::sqrt(st.sum[s_position_error][0] / st.hover_time[0]);
  const Eigen::Vector3d last(st.last_position[0][0], st.last_position[1][0],
                             st.last_position[2][0]);
  const Eigen::Vector3d desired(st.desired_position[0][0], st.desired_position[1][0],
                                st.desired_position[2][0]);
  m[final_position_error] = (last - desired).norm();
  m[max_tilt_deg] = st.min_cos_tilt[0] == kNoTilt
                        ? kNaN
                        : std::acos(std::clamp(st.min_cos_tilt[0], -1.0, 1.0)) * kDeg;
  m[yaw_drift_deg] = wrap_angle(st.last_yaw[0] - cfg_.scenario.desired_yaw) * kDeg;
  m[int_rotor_speed_sq] = st.sum[s_rotor_speed_sq][0];
  m[energy_J] = st.sum[s_power][0];
  m[saturation_fraction] = st.sum[s_saturation][0] / st.total_time[0];
  // The current (possibly partial) period counts; the first update has no predecessor.
  const long periods = st.updates[0];
  const long saturated = st.saturated_updates[0] + (st.period_saturated[0] ? 1 : 0);
  m[command_chatter] =
      st.updates[0] > 1
          ? std::sqrt(st.command_jump_sq[0] / (static_cast<double>(st.updates[0] - 1) * kRotors))
          : kNaN;
  m[saturated_update_fraction] =
      periods > 0 ? static_cast<double>(saturated) / static_cast<double>(periods) : kNaN;
  m[failure_time] = ok ? kNaN : own.end_time;
  return m;
}

}  // namespace quadmc::runner
