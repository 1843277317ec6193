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
constexpr double kNoTilt = 2.0;  // min_cos_tilt_ before any sample of the window (a cosine is <= 1)

// Integrand slots (the order of MetricsAccumulator::Row).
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
    const double qx = x[model::idx::attitude + 1], qz = x[model::idx::attitude + 3];
    return 1.0 - 2.0 * (qx * qx + qz * qz);
  }
  return std::cos(s.euler.x()) * std::cos(s.euler.y());
}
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
    : cfg_(cfg), ref_(reference) {}

void MetricsAccumulator::integrands(const flight::StepSample& s, Row& f) const {
  // Every slot is written (no fill first: its rep stos was a fifth of this function's time).
  if (ref_ && index_ < ref_->size() && ref_->row(index_)[0] == s.t) {
    const double* r = ref_->row(index_);
    for (int k = 0; k < 4; ++k) {
      const double d = r[1 + k] - s.rotor_speed[k];
      f[s_rotor1 + k] = d * d;
    }
    const Eigen::Vector3d dp(s.position.x() - r[5], s.position.y() - r[6], s.position.z() - r[7]);
    const Eigen::Vector3d dv(s.velocity_inertial.x() - r[8], s.velocity_inertial.y() - r[9],
                             s.velocity_inertial.z() - r[10]);
    f[s_position_dev] = dp.squaredNorm();
    f[s_velocity_dev] = dv.squaredNorm();
    const double dr = s.euler.x() - r[11], dq = s.euler.y() - r[12];
    const double dy = wrap_angle(s.euler.z() - r[13]);
    f[s_roll_dev] = dr * dr;
    f[s_pitch_dev] = dq * dq;
    f[s_yaw_dev] = dy * dy;
  } else {  // no reference: 0; a reference without this step's row: NaN
    for (std::size_t j = s_rotor1; j <= s_yaw_dev; ++j) f[j] = ref_ ? kNaN : 0.0;
  }
  f[s_velocity_error] = (s.desired_velocity - s.velocity_inertial).squaredNorm();
  const double dy = s.position.y() - cfg_.scenario.hover_altitude;
  f[s_altitude_error] = dy * dy;
  f[s_position_error] = s.position.x() * s.position.x() + dy * dy + s.position.z() * s.position.z();
  double w2 = 0.0, p = 0.0;
  for (int k = 0; k < kRotors; ++k) {
    w2 += s.rotor_speed[k] * s.rotor_speed[k];
    p += s.motor_voltage[k] * s.motor_current[k];
  }
  f[s_rotor_speed_sq] = w2;
  f[s_power] = p;
  f[s_saturation] = s.voltage_saturated / static_cast<double>(kRotors);
}

void MetricsAccumulator::on_start(const flight::StepSample& s) {
  index_ = 0;
  sum_.fill(0.0);
  hover_time_ = maneuver_time_ = total_time_ = 0.0;
  integrands(s, f_prev_);
  t_prev_ = s.t;
  prev_maneuvering_ = s.maneuvering;
  desired_position_ = Eigen::Vector3d(0.0, cfg_.scenario.hover_altitude, 0.0);
  vd_prev_ = s.desired_velocity;
  last_position_ = s.position;
  last_yaw_ = s.euler.z();
  min_cos_tilt_ = s.t >= cfg_.metrics.window_start - kWindowSlack ? cos_tilt(s) : kNoTilt;
  // The flight checked the ratio before starting; a config it rejects never gets here.
  ratio_ = flight::control_ratio(cfg_);
  phase_ = 0;
  updates_ = saturated_updates_ = 0;
  period_saturated_ = false;
  command_jump_sq_ = 0.0;
}

void MetricsAccumulator::on_step(const flight::StepSample& s) {
  ++index_;
  const bool period_start = phase_ == 0;  // (index_ - 1) % ratio_ == 0, counted, not divided
  if (++phase_ == ratio_) phase_ = 0;
  Row f;
  integrands(s, f);
  const double h = s.t - t_prev_;
  // The interval [t_prev_, s.t] belongs to the windows of its left end.
  const auto& w = cfg_.metrics;
  const bool in_window = t_prev_ >= w.window_start - kWindowSlack;
  const bool in_hover =
      in_window && !prev_maneuvering_ && t_prev_ >= w.hover_window_start - kWindowSlack;
  const bool in_maneuver = in_window && prev_maneuvering_ &&
                           t_prev_ >= cfg_.scenario.maneuver_start + w.maneuver_skip - kWindowSlack;
  if (in_window) {
    for (std::size_t j = 0; j < kIntegrands; ++j) {
      if (j == s_velocity_error && !in_maneuver) continue;
      if ((j == s_altitude_error || j == s_position_error) && !in_hover) continue;
      sum_[j] += 0.5 * (f_prev_[j] + f[j]) * h;
    }
    if (in_hover) hover_time_ += h;
    if (in_maneuver) maneuver_time_ += h;
    total_time_ += h;
  }
  // acos is decreasing: the largest tilt has the smallest cosine (one acos at the end). Samples
  // (not intervals) count from the window start on.
  if (s.t >= w.window_start - kWindowSlack) min_cos_tilt_ = std::min(min_cos_tilt_, cos_tilt(s));
  if (prev_maneuvering_) desired_position_ += 0.5 * (vd_prev_ + s.desired_velocity) * h;
  f_prev_ = f;
  t_prev_ = s.t;
  prev_maneuvering_ = s.maneuvering;
  vd_prev_ = s.desired_velocity;
  last_position_ = s.position;
  last_yaw_ = s.euler.z();
  // The sample after integrator step n = index_ - 1 carries the command of the update at step
  // n - n % ratio, made at the interval's left end; a new period begins when n % ratio == 0.
  // Only the updates (and periods) in the window count.
  if (!in_window) return;
  if (period_start) {
    if (updates_ > 0) {
      saturated_updates_ += period_saturated_ ? 1 : 0;
      for (int k = 0; k < kRotors; ++k) {
        const double d = s.rotor_speed_cmd[k] - last_command_[k];
        command_jump_sq_ += d * d;
      }
    }
    ++updates_;
    period_saturated_ = false;
    last_command_ = s.rotor_speed_cmd;
  }
  period_saturated_ = period_saturated_ || s.voltage_saturated > 0;
}

MetricValues MetricsAccumulator::finish(const flight::Outcome& own,
                                        flight::Status reference_status) const {
  MetricValues m;
  const bool ok = own.status == flight::Status::ok;
  const bool differences = ok && reference_status == flight::Status::ok;
  if (differences && ref_ && index_ + 1 != ref_->size())
    throw std::logic_error("a variant flew " + std::to_string(index_ + 1) +
                           " steps but its reference " + std::to_string(ref_->size()));
  for (std::size_t j = s_rotor1; j <= s_yaw_dev; ++j) m[j] = differences ? sum_[j] : kNaN;
  m[rms_velocity_error] = std::sqrt(sum_[s_velocity_error] / maneuver_time_);
  m[rms_altitude_error_hover] = std::sqrt(sum_[s_altitude_error] / hover_time_);
  m[rms_position_error_hover] = std::sqrt(sum_[s_position_error] / hover_time_);
  m[final_position_error] = (last_position_ - desired_position_).norm();
  m[max_tilt_deg] =
      min_cos_tilt_ == kNoTilt ? kNaN : std::acos(std::clamp(min_cos_tilt_, -1.0, 1.0)) * kDeg;
  m[yaw_drift_deg] = wrap_angle(last_yaw_ - cfg_.scenario.desired_yaw) * kDeg;
  m[int_rotor_speed_sq] = sum_[s_rotor_speed_sq];
  m[energy_J] = sum_[s_power];
  m[saturation_fraction] = sum_[s_saturation] / total_time_;
  // The current (possibly partial) period counts; the first update has no predecessor.
  const long periods = updates_;
  const long saturated = saturated_updates_ + (period_saturated_ ? 1 : 0);
  m[command_chatter] =
      updates_ > 1 ? std::sqrt(command_jump_sq_ / (static_cast<double>(updates_ - 1) * kRotors))
                   : kNaN;
  m[saturated_update_fraction] =
      periods > 0 ? static_cast<double>(saturated) / static_cast<double>(periods) : kNaN;
  m[failure_time] = ok ? kNaN : own.end_time;
  return m;
}

}  // namespace quadmc::runner
