#pragma once
// Per-run metrics (docs/metrics.md), accumulated on the fly by a flight observer, so no
// trajectory is stored. Integration rule everywhere: the trapezoid rule on the integrator grid,
// an interval [t_{i-1}, t_i] belonging to the phase (hover / manoeuvre) and to the time windows
// (FlightConfig::metrics, MetricWindows) of its left end.
//
// Difference metrics (e_rotor*, int_sq_*_dev) compare a run with its sample's reference variant
// step by step; the reference's signals come from a ReferenceTrack recorded while it flew.
// They are defined only when both the run and the reference flew the whole scenario (status ok):
// otherwise NaN. The reference's own difference metrics are exactly 0.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "quadmc/config/params.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/runner/metric_lanes.hpp"

namespace quadmc::runner {

enum Metric : std::size_t {
  e_rotor1,
  e_rotor2,
  e_rotor3,
  e_rotor4,
  int_sq_position_dev,
  int_sq_velocity_dev,
  int_sq_roll_dev,
  int_sq_pitch_dev,
  int_sq_yaw_dev,
  rms_velocity_error,
  rms_altitude_error_hover,
  rms_position_error_hover,
  final_position_error,
  max_tilt_deg,
  yaw_drift_deg,
  int_rotor_speed_sq,
  energy_J,
  saturation_fraction,
  command_chatter,
  saturated_update_fraction,
  failure_time,
  kMetricCount
};
inline constexpr std::size_t kDifferenceMetrics = int_sq_yaw_dev + 1;  // first 9 are differences

using MetricValues = std::array<double, kMetricCount>;

// Name, units and definition of every metric, in Metric order (also the HDF5 attributes).
const std::vector<io::MetricSpec>& metric_specs();
// Index of a metric by name; throws std::invalid_argument naming the known ones.
std::size_t metric_by_name(const std::string& name);

// The reference variant's per-step signals, preallocated once per thread and reused.
class ReferenceTrack {
 public:
  static constexpr std::size_t kStride = metric_lanes::kReferenceStride;
  void reserve(std::size_t steps) { data_.reserve(steps * kStride); }
  void clear() { data_.clear(); }
  void push(const flight::StepSample& s);
  std::size_t size() const { return data_.size() / kStride; }
  const double* row(std::size_t i) const { return data_.data() + i * kStride; }

 private:
  std::vector<double> data_;
};

// Records the reference's signals.
class ReferenceRecorder final : public flight::Observer {
 public:
  explicit ReferenceRecorder(ReferenceTrack& track) : track_(track) {}
  void on_start(const flight::StepSample& s) override {
    track_.clear();
    track_.push(s);
  }
  void on_step(const flight::StepSample& s) override { track_.push(s); }
  bool reads_wind() const override { return false; }

 private:
  ReferenceTrack& track_;
};

// Accumulates every metric of one flight. `reference` is the reference's track for difference
// metrics, or null when this flight is the reference itself. Its arithmetic is metric_lanes' at
// width 1; a lockstep batch observes its lanes' accumulators at once (observe_lanes).
class MetricsAccumulator final : public flight::Observer {
 public:
  MetricsAccumulator(const FlightConfig& cfg, const ReferenceTrack* reference);
  void on_start(const flight::StepSample& s) override;
  void on_step(const flight::StepSample& s) override;
  bool reads_wind() const override { return false; }
  const void* lane_kind() const override;
  std::unique_ptr<flight::LaneObservers> observe_lanes(
      std::span<flight::Observer* const> lanes) const override;

  // Final values given this run's and its reference's outcomes.
  MetricValues finish(const flight::Outcome& own, flight::Status reference_status) const;

 private:
  friend struct metric_lanes::Access;
  const FlightConfig& cfg_;
  metric_lanes::Setup<1> setup_;
  metric_lanes::State<1> state_;
};

}  // namespace quadmc::runner
