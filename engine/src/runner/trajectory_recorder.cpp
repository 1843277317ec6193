#include "trajectory_recorder.hpp"

#include <utility>

namespace quadmc::runner {
namespace {

void put3(io::Signal& s, const Eigen::Vector3d& v) {
  s.data.insert(s.data.end(), {v.x(), v.y(), v.z()});
}
void put4(io::Signal& s, const RotorArray& v) {
  s.data.insert(s.data.end(), v.begin(), v.end());
}

}  // namespace

TrajectoryRecorder::TrajectoryRecorder(int decimation)
    : decimation_(decimation < 1 ? 1 : decimation) {
  signals_ = {{"t", "s", 1, {}},
              {"position", "m", 3, {}},
              {"velocity_body", "m/s", 3, {}},
              {"euler", "rad", 3, {}},
              {"omega_body", "rad/s", 3, {}},
              {"rotor_speed", "rad/s", 4, {}},
              {"rotor_speed_cmd", "rad/s", 4, {}},
              {"motor_current", "A", 4, {}},
              {"motor_voltage", "V", 4, {}},
              {"wind_inertial", "m/s", 3, {}},
              {"desired_velocity", "m/s", 3, {}},
              {"velocity_inertial", "m/s", 3, {}}};
}

void TrajectoryRecorder::keep(const flight::StepSample& s) {
  signals_[0].data.push_back(s.t);
  put3(signals_[1], s.position);
  put3(signals_[2], s.velocity_body);
  put3(signals_[3], s.euler);
  put3(signals_[4], s.omega_body);
  put4(signals_[5], s.rotor_speed);
  put4(signals_[6], s.rotor_speed_cmd);
  put4(signals_[7], s.motor_current);
  put4(signals_[8], s.motor_voltage);
  put3(signals_[9], s.wind_inertial);
  put3(signals_[10], s.desired_velocity);
  put3(signals_[11], s.velocity_inertial);  // beside desired_velocity: the same frame
}

void TrajectoryRecorder::on_start(const flight::StepSample& s) {
  for (auto& sig : signals_) sig.data.clear();
  index_ = 0;
  keep(s);
  last_kept_ = true;
}

void TrajectoryRecorder::on_step(const flight::StepSample& s) {
  ++index_;
  last_kept_ = index_ % decimation_ == 0;
  if (last_kept_)
    keep(s);
  else {
    last_ = s;
    last_.state = nullptr;  // only the copied fields are used
  }
}

void TrajectoryRecorder::on_finish(const flight::Outcome&) {
  if (!last_kept_) keep(last_);  // the end of the flight is always kept
  last_kept_ = true;
}

io::Trajectory TrajectoryRecorder::take(const std::string& variant, const Factors& factors) {
  io::Trajectory t{variant, factors, std::move(signals_)};
  signals_ = t.signals;
  for (auto& sig : signals_) sig.data.clear();
  return t;
}

}  // namespace quadmc::runner
