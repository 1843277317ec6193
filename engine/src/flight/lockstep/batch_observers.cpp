// The lockstep batch's observers: one by one (their lists), or lane observers served the
// batch's arrays after each step, each lane released once after the last step it saw.
#include <exception>

#include "batch_state.hpp"

namespace quadmc::flight::lockstep::batch_detail {

// Lane l's observers of every step one by one, and its lane observers into their kinds (a kind's
// second observer in one lane opens another of that kind).
void Batch::sort_observers(int l) {
  for (Observer* o : run_[l]->observers) {
    if (!o->reads_steps()) continue;
    const void* key = o->lane_kind();
    if (!key) {
      step_observers_[l].push_back(o);
      continue;
    }
    std::size_t k = 0;
    while (k < kinds_.size() && (kinds_[k].key != key || kinds_[k].lanes[l])) ++k;
    if (k == kinds_.size()) kinds_.emplace_back().key = key;
    kinds_[k].lanes[l] = o;
  }
}

// Each kind's LaneObservers, from the lanes still flying after on_start (a lane that failed
// there is released at once); a kind that cannot be observed at once goes lane by lane.
void Batch::observe_lanes() {
  for (std::size_t k = 0; k < kinds_.size();) {
    LaneKind& kind = kinds_[k];
    Observer* first = nullptr;
    for (int l = 0; l < n_; ++l) {
      if (!alive_[l]) kind.lanes[l] = nullptr;
      if (!first) first = kind.lanes[l];
    }
    if (first) kind.observers = first->observe_lanes(std::span<Observer* const>(kind.lanes, B_));
    if (first && !kind.observers)
      for (int l = 0; l < n_; ++l)
        if (kind.lanes[l]) step_observers_[l].push_back(kind.lanes[l]);
    if (!kind.observers)
      kinds_.erase(kinds_.begin() + static_cast<std::ptrdiff_t>(k));
    else
      ++k;
  }
  for (int l = 0; l < n_; ++l) released_[l] = !alive_[l];
}

// The values of every lane the kernel's arrays do not hold, as fill_sample works them out.
void Batch::lane_values(double t) {
  for (int l = 0; l < B_; ++l) {
    const Eigen::Vector3d& desired = mem(l).step.desired;
    for (int i = 0; i < 3; ++i) desired_[i * B_ + l] = desired[i];
  }
  for (int l = 0; l < B_; ++l) {
    maneuvering_[l] = t >= maneuver_start_[l];  // flight::maneuvering
    int saturated = 0;
    for (int r = 0; r < kRotors; ++r) {
      const double v = motor_[r * B_ + l];
      saturated += (v <= 0.0 || v >= voltage_max_[l]) ? 1 : 0;
    }
    saturated_[l] = saturated;
  }
}

// The lane observers see the step every lane flying at its start took (a lane that stopped at it
// is released after). An exception there fails every lane the kind still observes.
void Batch::observe_step(double t) {
  const LaneStep step{B_,        t,
                      x_,        velocity_inertial_,
                      euler_,    cmd_,
                      motor_,    motor_ + 4 * B_,
                      desired_,  maneuvering_,
                      saturated_};
  for (LaneKind& kind : kinds_) {
    try {
      kind.observers->on_step(step);
    } catch (const std::exception& e) {
      for (int l = 0; l < n_; ++l)
        if (kind.lanes[l] && alive_[l]) fail(l, e.what(), t);
    } catch (...) {
      for (int l = 0; l < n_; ++l)
        if (kind.lanes[l] && alive_[l]) fail(l, "unknown exception", t);
    }
  }
  release_stopped();
}

// Every stopped lane's lane observers get their state back, once.
void Batch::release_stopped() {
  for (int l = 0; l < n_; ++l) {
    if (alive_[l] || released_[l]) continue;
    released_[l] = true;
    for (LaneKind& kind : kinds_)
      if (kind.lanes[l]) kind.observers->release(l);
  }
}

}  // namespace quadmc::flight::lockstep::batch_detail
