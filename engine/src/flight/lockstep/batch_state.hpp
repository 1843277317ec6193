#pragma once
// The lockstep batch's state and steps (internal to the flight module): batch.cpp flies it,
// batch_observers.cpp serves its observers (one by one, or lane observers at once).

#include <exception>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "batch.hpp"
#include "consts.hpp"
#include "quadmc/control/controller.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/ground.hpp"
#include "quadmc/model/dynamics.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/turbulence.hpp"

namespace quadmc::flight::lockstep::batch_detail {

namespace idx = model::idx;

struct Member {
  GroupPlan* plan = nullptr;
  GroupStep step;  // the draws, the gust speeds and the desired velocity of the current step
  control::Reference ref;
  int live = 0;  // lanes still flying
};

class Batch {
 public:
  Batch(std::span<const Slot> slots, const Kernel& kernel, int B) : kernel_(kernel), B_(B) {
    n_ = static_cast<int>(slots.size());
    for (int l = 0; l < B_; ++l) {
      const Slot& s = slots[l < n_ ? l : 0];  // a lane past the runs rests, like lane 0's
      int m = 0;
      while (m < members_ && member_[m].plan != s.plan) ++m;
      if (m == members_) {
        member_[members_].plan = s.plan;
        ++members_;
      }
      mem_[l] = m;
      if (l < n_) {
        run_[l] = &s.plan->group->runs[s.run];
        out_[l] = &s.plan->out[s.run];
      }
    }
  }

  void fly();

 private:
  // One kind of lane observer: its observer in each lane (or null) and their LaneObservers.
  struct LaneKind {
    const void* key = nullptr;
    Observer* lanes[kMaxLanes] = {};
    std::unique_ptr<LaneObservers> observers;
  };
  void sort_observers(int l);
  void observe_lanes();
  void lane_values(double t);
  void observe_step(double t);
  void release_stopped();
  void turbulence(double dt);
  void set_altitude(int l, const model::turbulence::AltitudeScales& a) {
    const double v[5] = {a.h_ft, a.Lw, a.Luv, a.sigma_w, a.sigma_uv};
    for (int i = 0; i < 5; ++i) alt_[i * B_ + l] = v[i];
  }
  void get_rotation(int l) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R_[l](i, j) = rot_[(3 * i + j) * B_ + l];
  }
  void set_rotation(int l) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rot_[(3 * i + j) * B_ + l] = R_[l](i, j);
  }
  // euler_ holds the Euler angles of R_: the kernel's after a step, these where the batch set R_
  // itself (the start, a lane held on the ground). The controller and the sample read them.
  void set_euler(int l) {
    const Eigen::Vector3d e = model::euler_from_rotation(R_[l]);
    for (int i = 0; i < 3; ++i) euler_[i * B_ + l] = e[i];
  }
  Eigen::Vector3d euler(int l) const { return {euler_[l], euler_[B_ + l], euler_[2 * B_ + l]}; }
  double& X(int i, int l) { return x_[i * B_ + l]; }
  Member& mem(int l) { return member_[mem_[l]]; }
  const GroupPlan& plan(int l) { return *member_[mem_[l]].plan; }
  const FlightConfig& cfg(int l) { return *plan(l).group->cfg; }
  void gather(int l) {
    for (int i = 0; i < idx::size; ++i) xs_[l][i] = X(i, l);
  }
  void scatter(int l) {
    for (int i = 0; i < idx::size; ++i) X(i, l) = xs_[l][i];
  }
  // The lane stops: no more observers, and before the next step (once the lane observers saw
  // this one) its state rests (finite, whatever it was).
  void stop(int l) {
    alive_[l] = false;
    --mem(l).live;
    to_rest_[l] = true;
  }
  void rest_stopped() {
    for (int l = 0; l < n_; ++l) {
      if (!to_rest_[l]) continue;
      to_rest_[l] = false;
      xs_[l] = model::initial_state();
      scatter(l);
      for (int r = 0; r < kRotors; ++r) cmd_[r * B_ + l] = 0.0;
      for (int i = 0; i < 3; ++i) turb_[i * B_ + l] = 0.0;
    }
  }
  void fail(int l, const char* what, double t) {
    out_[l]->status = Status::error;
    out_[l]->end_time = t;
    out_[l]->message = error_message(what, t);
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
  int B_, n_ = 0, members_ = 0;
  Member member_[kMaxLanes];
  int mem_[kMaxLanes] = {};
  const LockstepRun* run_[kMaxLanes] = {};
  Outcome* out_[kMaxLanes] = {};

  Consts k_{};
  alignas(64) double x_[idx::size * kMaxLanes] = {};
  alignas(64) double rot_[9 * kMaxLanes] = {};
  alignas(64) double euler_[3 * kMaxLanes] = {};
  alignas(64) double motor_[8 * kMaxLanes] = {};
  alignas(64) double fine_[kMaxLanes] = {};
  alignas(64) double limit_sq_[3 * kMaxLanes] = {};
  alignas(64) double cmd_[kRotors * kMaxLanes] = {};
  alignas(64) double turb_[3 * kMaxLanes] = {};
  alignas(64) double fac_[5 * kMaxLanes] = {};
  alignas(64) double profile_[kMaxLanes] = {};
  alignas(64) double gust_[3 * kMaxLanes] = {};
  model::StateVector xs_[kMaxLanes];
  Eigen::Matrix3d R_[kMaxLanes];
  model::Inputs u_[kMaxLanes];
  control::ControllerState cs_[kMaxLanes];
  GroundState ground_[kMaxLanes];
  // The kernel's filter: the memo of the altitude scales (AltitudeScales h_ft, Lw, Luv, sigma_w,
  // sigma_uv, [5][lane], which the kernel keeps), the step's normals and the filter's state u, v,
  // w1, w2, each [4][lane].
  alignas(64) double alt_[5 * kMaxLanes] = {};
  alignas(64) double normals_[4 * kMaxLanes] = {};
  alignas(64) double tstate_[4 * kMaxLanes] = {};
  StepSample sample_[kMaxLanes];
  bool with_wind_[kMaxLanes] = {};
  bool alive_[kMaxLanes] = {};
  bool to_rest_[kMaxLanes] = {};
  // Each lane's observers of every step one by one (sample_), and the lane observers' kinds.
  std::vector<Observer*> step_observers_[kMaxLanes];
  std::vector<LaneKind> kinds_;
  bool released_[kMaxLanes] = {};  // the lane observers gave the lane's observers back their state
  // The lane observers' values beyond the kernel's arrays, [quantity][lane].
  alignas(64) double velocity_inertial_[3 * kMaxLanes] = {};
  alignas(64) double desired_[3 * kMaxLanes] = {};
  bool maneuvering_[kMaxLanes] = {};
  int saturated_[kMaxLanes] = {};
  double maneuver_start_[kMaxLanes] = {}, voltage_max_[kMaxLanes] = {};  // each lane's config
  long next_check_[kMaxLanes] = {};  // the next step count at which a lane checks its limit
};

}  // namespace quadmc::flight::lockstep::batch_detail
