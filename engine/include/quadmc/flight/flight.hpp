#pragma once
// One closed-loop flight: controller at its rate (zero-order hold), integrator steps, ground
// contact, divergence detection, and observers notified at every integrator step.
// A flight is a pure function of (config, factors, turbulence stream seed); nothing is shared.

#include <Eigen/Core>
#include <memory>
#include <span>
#include <string>

#include "quadmc/config/params.hpp"
#include "quadmc/flight/lane_observer.hpp"
#include "quadmc/model/state.hpp"
#include "quadmc/random/stream.hpp"

namespace quadmc::flight {

enum class Status : int {
  ok = 0,             // flew the whole scenario
  diverged = 1,       // non-finite or unbounded state
  tilt_exceeded = 2,  // tilt of the rotor axis beyond 90 degrees
  crashed = 3,        // touched the ground after lift-off
  timeout = 4,        // wall-time limit passed (set by the runner's limit)
  error = 5,          // an exception inside the flight (message says which)
  grounded = 6,       // never left the ground: thrust never exceeded the weight
};
inline constexpr const char* kStatusNames[] = {"ok",      "diverged", "tilt_exceeded", "crashed",
                                               "timeout", "error",    "grounded"};

// Everything an observer may want at one instant (after the step that ends at t).
struct StepSample {
  double t = 0.0;                                               // s
  const model::StateVector* state = nullptr;                    // full state at t
  Eigen::Vector3d position = Eigen::Vector3d::Zero();           // inertial, m
  Eigen::Vector3d velocity_body = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d velocity_inertial = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();              // gamma, theta, psi [rad]
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();         // rad/s
  RotorArray rotor_speed{};                                     // rad/s
  RotorArray rotor_speed_cmd{};                                 // rad/s, held command
  RotorArray motor_current{};                                   // A
  RotorArray motor_voltage{};                                   // V
  Eigen::Vector3d wind_inertial = Eigen::Vector3d::Zero();      // m/s (NaN: no observer reads it)
  Eigen::Vector3d desired_velocity = Eigen::Vector3d::Zero();   // inertial, m/s
  bool maneuvering = false;                                     // t >= scenario.maneuver_start
  int voltage_saturated = 0;  // how many motors are at a voltage limit
};

struct Outcome {
  Status status = Status::ok;
  double end_time = 0.0;  // s: scenario end, or the time the flight failed
  long steps = 0;         // integrator steps taken
  std::string message;    // empty when ok
  int batch_runs = 1;     // runs flown in lockstep with this one, itself included (fly: 1)
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_start(const StepSample& initial) { (void)initial; }
  virtual void on_step(const StepSample& s) = 0;
  virtual void on_finish(const Outcome& outcome) { (void)outcome; }
  // False if this observer never reads StepSample::wind_inertial: when no observer does, the
  // flight loop leaves it NaN and saves the wind's evaluation at every step.
  virtual bool reads_wind() const { return true; }
  // False if on_step does nothing (an observer of on_start and on_finish only): a lockstep batch
  // then fills no sample for it.
  virtual bool reads_steps() const { return true; }
  // An observer a lockstep batch may observe together with the other lanes' observers of its kind
  // returns a key shared by that kind (null, the default: on_step lane by lane), and
  // observe_lanes gives their LaneObservers: lanes[l] is lane l's observer of this kind (this one
  // among them) or null, lanes.size() the batch's width; null if it cannot. A lane observer sees
  // each step as if it came first in its run's observer list, and never reads the wind.
  virtual const void* lane_kind() const { return nullptr; }
  virtual std::unique_ptr<LaneObservers> observe_lanes(std::span<Observer* const> lanes) const {
    (void)lanes;
    return nullptr;
  }
};

struct Limits {
  double max_speed = 100.0;   // m/s: faster counts as diverged
  double max_rate = 100.0;    // rad/s
  double max_distance = 1e4;  // m
  // Called every `check_every` steps; returns true to stop with Status::timeout.
  bool (*should_stop)(void* ctx) = nullptr;
  void* stop_ctx = nullptr;
  int check_every = 1000;
};

// Integrator steps per control update, round(1 / (rate_hz dt)). Throws std::invalid_argument
// unless dt > 0 and the ratio is an integer >= 1 to 1e-9 relative: the controller then updates
// exactly on its clock and the zero-order hold spans whole integrator steps.
long control_ratio(const FlightConfig& cfg);

// Integrator steps of the whole scenario, round(duration / dt); throws unless an integer to 1e-9.
long scenario_steps(const FlightConfig& cfg);

// Fly one flight: the lockstep batch of one run at width 1 (fly_lockstep at Simd::scalar), the
// scalar path. Never throws: an exception inside becomes Status::error with its message.
// Turbulence (cfg.wind.turbulence.enabled) is stepped whether or not factors.wind is on, so every
// variant of a sample draws the same normals; `turbulence` must then be non-null, and the flight
// draws from a copy of it.
// Observers see on_start (t = 0, before the first update), on_step after every integrator step
// (t = dt, 2 dt, ...), and on_finish with the outcome.
Outcome fly(const FlightConfig& cfg, const Factors& factors, const random::Stream* turbulence,
            std::span<Observer* const> observers, const Limits& limits = {});

}  // namespace quadmc::flight
