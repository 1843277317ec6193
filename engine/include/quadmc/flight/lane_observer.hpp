#pragma once
// Observers a lockstep batch serves all its lanes at once (quadmc/flight/lockstep.hpp): after
// every step the batch hands them its structure-of-arrays values instead of a StepSample per lane
// and a virtual call per lane (the runner's metrics: docs/performance.md, "Lane observers").

namespace quadmc::flight {

// A lockstep batch at the end of the step that ends at t: StepSample's fields, structure of
// arrays, quantity i of lane l at [i * lanes + l] (the state: model::idx's quantities). A lane
// the batch no longer observes (stopped, or past the batch's runs) holds values to be ignored.
struct LaneStep {
  int lanes = 0;
  double t = 0.0;
  const double* state = nullptr;              // [model::idx::size]
  const double* velocity_inertial = nullptr;  // [3]
  const double* euler = nullptr;              // [3]
  const double* rotor_speed_cmd = nullptr;    // [4]
  const double* motor_voltage = nullptr;      // [4]
  const double* motor_current = nullptr;      // [4]
  const double* desired_velocity = nullptr;   // [3]
  const bool* maneuvering = nullptr;          // [1]
  const int* voltage_saturated = nullptr;     // [1]
};

// One kind of observer of a batch's lanes (Observer::observe_lanes), observed at once.
class LaneObservers {
 public:
  virtual ~LaneObservers() = default;
  // The step every lane still observed took (the others' results are thrown away at release).
  virtual void on_step(const LaneStep& s) = 0;
  // Lane l is no longer observed: its run stopped after the last step it saw, or the batch is
  // over. Its observer gets back what it accumulated (its on_finish comes after).
  virtual void release(int lane) = 0;
};

}  // namespace quadmc::flight
