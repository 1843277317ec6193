#pragma once
// Test observer: keeps every sample's scalar fields (StepSample::state points into the loop's
// storage, so it is copied) and counts the callbacks.

#include <vector>

#include "quadmc/flight/flight.hpp"

namespace quadmc::flight::testing {

struct Recorded {
  double t;
  Eigen::Vector3d position, velocity_body, velocity_inertial, euler, omega, wind, desired;
  RotorArray w, w_cmd, current, voltage;
  bool maneuvering;
  model::StateVector state;
};

class Recorder : public Observer {
 public:
  explicit Recorder(bool wind = true) : wind_(wind) {}
  bool reads_wind() const override { return wind_; }
  void on_start(const StepSample& s) override {
    ++starts;
    initial = copy(s);
  }
  void on_step(const StepSample& s) override { samples.push_back(copy(s)); }
  void on_finish(const Outcome& o) override {
    ++finishes;
    outcome = o;
  }

  int starts = 0, finishes = 0;
  Recorded initial{};
  std::vector<Recorded> samples;
  Outcome outcome;

 private:
  bool wind_;
  static Recorded copy(const StepSample& s) {
    return {s.t,           s.position,        s.velocity_body, s.velocity_inertial,
            s.euler,       s.omega_body,      s.wind_inertial, s.desired_velocity,
            s.rotor_speed, s.rotor_speed_cmd, s.motor_current, s.motor_voltage,
            s.maneuvering, *s.state};
  }
};

// Fly with one recorder attached.
inline Outcome fly_recorded(const FlightConfig& cfg, const Factors& f, Recorder& rec,
                            const random::Stream* turbulence = nullptr, const Limits& limits = {}) {
  Observer* obs[] = {&rec};
  return fly(cfg, f, turbulence, obs, limits);
}

// The paper's three model variants (MODEL.md section 3).
inline Factors simplified() {
  return {};
}
inline Factors no_friction() {
  Factors f;
  f.centripetal = f.gyro = true;
  return f;
}
inline Factors full() {
  Factors f = no_friction();
  f.drag = f.wind = true;
  return f;
}

}  // namespace quadmc::flight::testing
