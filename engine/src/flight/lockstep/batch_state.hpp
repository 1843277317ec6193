#pragma once
// The lockstep batch's state and steps (internal to the flight module): batch.cpp flies it,
// batch_observers.cpp serves its observers (one by one, or lane observers at once).

#include <exception>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "../../model/lanes/consts.hpp"
#include "batch.hpp"
#include "quadmc/control/controller.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/ground.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/turbulence.hpp"

namespace quadmc::flight::lockstep::batch_detail {

namespace idx = model::idx;

// A group (configuration) with lanes in the batch.
struct BatchGroup {
  GroupPlan* plan = nullptr;
  GroupStep step;  // the draws, the gust speeds and the desired velocity of the current step
  control::Reference ref;
  int live = 0;  // lanes still flying
};

// What the kernel reads and writes, [quantity][lane] (model/lanes/kernel.hpp, StepIO and
// TurbulenceIO), and the lane observers' values beyond them.
struct KernelArrays {
  alignas(64) double state[idx::size * kMaxLanes] = {};
  alignas(64) double rotation[9 * kMaxLanes] = {};
  alignas(64) double euler[3 * kMaxLanes] = {};
  alignas(64) double motor[8 * kMaxLanes] = {};   // voltages, then currents
  alignas(64) double quick_pass[kMaxLanes] = {};  // 1: check_divergence certainly passes
  alignas(64) double limit_sq[3 * kMaxLanes] = {};
  alignas(64) double command[kRotors * kMaxLanes] = {};
  alignas(64) double turbulence[3 * kMaxLanes] = {};
  alignas(64) double factors[model::lanes::kFactorCount * kMaxLanes] = {};
  alignas(64) double profile[kMaxLanes] = {};
  alignas(64) double gust[3 * kMaxLanes] = {};
  alignas(64) double velocity_inertial[3 * kMaxLanes] = {};
  // The Dryden filter: the memo of the altitude scales (AltitudeScales h_ft, Lw, Luv, sigma_w,
  // sigma_uv, [5][lane], which the kernel keeps), the step's normals and the filter's state u, v,
  // w1, w2, each [4][lane].
  alignas(64) double dryden_altitude[5 * kMaxLanes] = {};
  alignas(64) double normals[4 * kMaxLanes] = {};
  alignas(64) double dryden_state[4 * kMaxLanes] = {};
  alignas(64) double desired[3 * kMaxLanes] = {};  // the lane observers' desired velocity
};

// One lane's run and what the loop keeps of it besides the kernel's arrays.
struct LaneControl {
  const LockstepRun* run = nullptr;
  Outcome* out = nullptr;
  int group = 0;         // index into the batch's groups
  model::StateVector x;  // the state, brought up to date from the arrays where it is read
  Eigen::Matrix3d R;     // its rotation, likewise
  model::Inputs inputs;  // the held command and turbulence
  control::ControllerState controller;
  GroundState ground;
  bool flying = false;        // not stopped (failed, or past the runs)
  bool to_rest = false;       // stopped at this step: rest its state before the next
  long next_limit_check = 0;  // the step count at which the caller's limit is asked next
};

// One kind of lane observer: its observer in each lane (or null) and their LaneObservers.
struct LaneKind {
  const void* key = nullptr;
  Observer* lanes[kMaxLanes] = {};
  std::unique_ptr<LaneObservers> observers;
};

// The batch's observers: each lane's of every step one by one (with the lane's sample), and the
// lane observers' kinds with the values they read beyond the kernel's arrays.
struct ObservedLanes {
  StepSample sample[kMaxLanes];
  bool with_wind[kMaxLanes] = {};
  std::vector<Observer*> one_by_one[kMaxLanes];
  std::vector<LaneKind> kinds;
  bool released[kMaxLanes] = {};  // the lane observers gave the lane's observers back their state
  bool maneuvering[kMaxLanes] = {};
  int saturated[kMaxLanes] = {};
  double maneuver_start[kMaxLanes] = {}, voltage_max[kMaxLanes] = {};  // each lane's config
};

class Batch {
 public:
  Batch(std::span<const LaneRun> slots, const Kernel& kernel, int B) : kernel_(kernel), B_(B) {
    n_ = static_cast<int>(slots.size());
    for (int l = 0; l < B_; ++l) {
      const LaneRun& s = slots[l < n_ ? l : 0];  // a lane past the runs rests, like lane 0's
      int m = 0;
      while (m < group_count_ && groups_[m].plan != s.plan) ++m;
      if (m == group_count_) {
        groups_[group_count_].plan = s.plan;
        ++group_count_;
      }
      lane_[l].group = m;
      if (l < n_) {
        lane_[l].run = &s.plan->group->runs[s.run];
        lane_[l].out = &s.plan->out[s.run];
      }
    }
  }

  void fly();

 private:
  void start(int l);
  void update_controls(double t, bool ideal);
  void prepare_step(long n, const GroupPlan& shape);
  void after_step(int l, long n, double t);
  void observe_one_by_one(int l, double t);
  void finish(double t);
  void sort_observers(int l);
  void observe_lanes();
  void lane_values(double t);
  void observe_step(double t);
  void release_stopped();
  void turbulence(double dt);
  void set_altitude(int l, const model::turbulence::AltitudeScales& a) {
    const double v[5] = {a.h_ft, a.Lw, a.Luv, a.sigma_w, a.sigma_uv};
    for (int i = 0; i < 5; ++i) arrays_.dryden_altitude[i * B_ + l] = v[i];
  }
  void get_rotation(int l) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) lane_[l].R(i, j) = arrays_.rotation[(3 * i + j) * B_ + l];
  }
  void set_rotation(int l) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) arrays_.rotation[(3 * i + j) * B_ + l] = lane_[l].R(i, j);
  }
  // arrays_.euler holds the Euler angles of R: the kernel's after a step, these where the batch
  // set R itself (the start, a lane held on the ground). The controller and the sample read them.
  void set_euler(int l) {
    const Eigen::Vector3d e = model::euler_from_rotation(lane_[l].R);
    for (int i = 0; i < 3; ++i) arrays_.euler[i * B_ + l] = e[i];
  }
  Eigen::Vector3d euler(int l) const {
    return {arrays_.euler[l], arrays_.euler[B_ + l], arrays_.euler[2 * B_ + l]};
  }
  double& state(int i, int l) { return arrays_.state[i * B_ + l]; }
  BatchGroup& group_of(int l) { return groups_[lane_[l].group]; }
  const GroupPlan& plan(int l) { return *groups_[lane_[l].group].plan; }
  const FlightConfig& cfg(int l) { return *plan(l).group->cfg; }
  void gather(int l) {
    for (int i = 0; i < idx::size; ++i) lane_[l].x[i] = state(i, l);
  }
  void scatter(int l) {
    for (int i = 0; i < idx::size; ++i) state(i, l) = lane_[l].x[i];
  }
  // The lane stops: no more observers, and before the next step (once the lane observers saw
  // this one) its state rests (finite, whatever it was).
  void stop(int l) {
    lane_[l].flying = false;
    --group_of(l).live;
    lane_[l].to_rest = true;
  }
  void rest_stopped() {
    for (int l = 0; l < n_; ++l) {
      if (!lane_[l].to_rest) continue;
      lane_[l].to_rest = false;
      lane_[l].x = model::initial_state();
      scatter(l);
      for (int r = 0; r < kRotors; ++r) arrays_.command[r * B_ + l] = 0.0;
      for (int i = 0; i < 3; ++i) arrays_.turbulence[i * B_ + l] = 0.0;
    }
  }
  void fail(int l, const char* what, double t) {
    lane_[l].out->status = Status::error;
    lane_[l].out->end_time = t;
    lane_[l].out->message = error_message(what, t);
    stop(l);
  }
  template <class F>
  void guarded(int l, double t, F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      fail(l, e.what(), t);
    } catch (...) {
      fail(l, "unknown exception", t);
    }
  }

  Kernel kernel_;
  int B_, n_ = 0, group_count_ = 0;
  BatchGroup groups_[kMaxLanes];
  model::lanes::Consts k_{};
  KernelArrays arrays_;
  LaneControl lane_[kMaxLanes];
  ObservedLanes observed_;
};

}  // namespace quadmc::flight::lockstep::batch_detail
