#pragma once
// The kept trajectory of one run: an observer that records the signals of every `decimation`-th
// step (step 0 and the last step always) into io::Signal columns, taken as an io::Trajectory when
// the run is over.

#include <string>
#include <vector>

#include "quadmc/config/params.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/io/results.hpp"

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
  long index_ = 0;             // the step last seen
  bool last_kept_ = false;     // whether that step was recorded
  flight::StepSample last_{};  // that step, when it was not (the end of a flight is always kept)
  std::vector<io::Signal> signals_;
};

}  // namespace quadmc::runner
