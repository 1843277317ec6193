#pragma once
// One Monte Carlo sample of a study: every variant flown on the sample's configuration with a
// fresh copy of the sample's turbulence stream (common random numbers across variants), the
// reference first so the others' difference metrics accumulate on the fly against its track.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "quadmc/flight/lockstep.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/runner/metrics.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::runner {

// Keeps t, position, velocity_body, euler, omega_body, rotor_speed, rotor_speed_cmd,
// motor_current, motor_voltage, wind_inertial, desired_velocity, velocity_inertial every
// `decimation` steps (step 0 and the last step always).
class TrajectoryRecorder final : public flight::Observer {
 public:
  explicit TrajectoryRecorder(int decimation);
  void on_start(const flight::StepSample& s) override;
  void on_step(const flight::StepSample& s) override;
  void on_finish(const flight::Outcome& o) override;
  io::Trajectory take(const std::string& variant, const Factors& factors);

 private:
  void keep(const flight::StepSample& s);
  int decimation_;
  long index_ = 0;
  bool last_kept_ = false;
  flight::StepSample last_{};
  model::StateVector last_state_{};
  std::vector<io::Signal> signals_;
};

struct SampleOptions {
  bool keep_trajectories = false;
  int decimation = 10;
  double run_time_limit_s = 60.0;                // wall time per flight; then status timeout
  const std::atomic<bool>* interrupt = nullptr;  // set: stop, and return std::nullopt
  std::vector<bool> variants;                    // which to fly (empty: all); the reference
                                                 // is flown whenever any other is
  // Flight path: the lockstep kernel of an instruction set, or flight::fly one run at a time
  // (Simd::scalar); empty: flight::simd_level(). The results are the same bit for bit.
  std::optional<flight::Simd> simd;
};

// Per-thread scratch reused across samples (the reference's track, preallocated).
struct SampleScratch {
  ReferenceTrack reference;
};

// When a flight started at `start` with a wall-time limit of `limit_s` seconds must stop: the
// clock's maximum (no limit) when the limit does not fit in the clock's range.
std::chrono::steady_clock::time_point wall_deadline(std::chrono::steady_clock::time_point start,
                                                    double limit_s);

// Rows of one sample: a run not selected by `options.variants` keeps status kStatusNotRun.
std::optional<io::SampleRows> fly_sample(const study::Study& s, std::uint64_t sample,
                                         const SampleOptions& options, SampleScratch& scratch);

}  // namespace quadmc::runner
