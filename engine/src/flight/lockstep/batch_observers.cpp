// The lockstep batch's observers: one by one (their lists), or lane observers served the
// batch's arrays after each step, each lane released once after the last step it saw.
#include <exception>

#include "../sample.hpp"
#include "batch_state.hpp"

namespace quadmc::flight::lockstep::batch_detail {

// Lane l's observers of every step one by one, and its lane observers into their kinds (a kind's
// second observer in one lane opens another of that kind).
void Batch::sort_observers(int l) {
  for (Observer* o : lane_[l].run->observers) {
    if (!o->reads_steps()) continue;
    const void* key = o->lane_kind();
    if (!key) {
      observed_.one_by_one[l].push_back(o);
      continue;
    }
    std::size_t k = 0;
    while (k < observed_.kinds.size() &&
           (observed_.kinds[k].key != key || observed_.kinds[k].lanes[l]))
      ++k;
    if (k == observed_.kinds.size()) observed_.kinds.emplace_back().key = key;
    observed_.kinds[k].lanes[l] = o;
  }
}

// Each kind's LaneObservers, from the lanes still flying after on_start (a lane that failed
// there is released at once); a kind that cannot be observed at once goes lane by lane.
void Batch::observe_lanes() {
  for (std::size_t k = 0; k < observed_.kinds.size();) {
    LaneKind& kind = observed_.kinds[k];
    Observer* first = nullptr;
    for (int l = 0; l < n_; ++l) {
      if (!lane_[l].flying) kind.lanes[l] = nullptr;
      if (!first) first = kind.lanes[l];
    }
    if (first) kind.observers = first->observe_lanes(std::span<Observer* const>(kind.lanes, B_));
    if (first && !kind.observers)
      for (int l = 0; l < n_; ++l)
        if (kind.lanes[l]) observed_.one_by_one[l].push_back(kind.lanes[l]);
    if (!kind.observers)
      observed_.kinds.erase(observed_.kinds.begin() + static_cast<std::ptrdiff_t>(k));
    else
      ++k;
  }
  for (int l = 0; l < n_; ++l) observed_.released[l] = !lane_[l].flying;
}

// Lane l's observers of every step, one by one, with its sample at t (the kernel's motor outputs:
// the ground holds no rotor speed, so they are those of the lane's state).
void Batch::observe_one_by_one(int l, double t) {
  guarded(l, t, [&] {
    model::Outputs motors;
    for (int r = 0; r < kRotors; ++r) {
      motors.motor_voltage[r] = arrays_.motor[r * B_ + l];
      motors.motor_current[r] = arrays_.motor[(4 + r) * B_ + l];
    }
    detail::fill_sample(observed_.sample[l], *plan(l).plant, observed_.with_wind[l], t, lane_[l].x,
                        lane_[l].R, lane_[l].inputs, group_of(l).step.desired, motors, euler(l));
    for (Observer* o : observed_.one_by_one[l]) o->on_step(observed_.sample[l]);
  });
}

// The values of every lane the kernel's arrays do not hold, as fill_sample works them out.
void Batch::lane_values(double t) {
  for (int l = 0; l < B_; ++l) {
    const Eigen::Vector3d& desired = group_of(l).step.desired;
    for (int i = 0; i < 3; ++i) arrays_.desired[i * B_ + l] = desired[i];
  }
  for (int l = 0; l < B_; ++l) {
    observed_.maneuvering[l] = t >= observed_.maneuver_start[l];  // flight::maneuvering
    int saturated = 0;
    for (int r = 0; r < kRotors; ++r) {
      const double v = arrays_.motor[r * B_ + l];
      saturated += (v <= 0.0 || v >= observed_.voltage_max[l]) ? 1 : 0;
    }
    observed_.saturated[l] = saturated;
  }
}

// The lane observers see the step every lane flying at its start took (a lane that stopped at it
// is released after). An exception there fails every lane the kind still observes.
void Batch::observe_step(double t) {
  const LaneStep step{B_,
                      t,
                      arrays_.state,
                      arrays_.velocity_inertial,
                      arrays_.euler,
                      arrays_.command,
                      arrays_.motor,
                      arrays_.motor + 4 * B_,
                      arrays_.desired,
                      observed_.maneuvering,
                      observed_.saturated};
  for (LaneKind& kind : observed_.kinds) {
    try {
      kind.observers->on_step(step);
    } catch (const std::exception& e) {
      for (int l = 0; l < n_; ++l)
        if (kind.lanes[l] && lane_[l].flying) fail(l, e.what(), t);
    } catch (...) {
      for (int l = 0; l < n_; ++l)
        if (kind.lanes[l] && lane_[l].flying) fail(l, "unknown exception", t);
    }
  }
  release_stopped();
}

// Every stopped lane's lane observers get their state back, once.
void Batch::release_stopped() {
  for (int l = 0; l < n_; ++l) {
    if (lane_[l].flying || observed_.released[l]) continue;
    observed_.released[l] = true;
    for (LaneKind& kind : observed_.kinds)
      if (kind.lanes[l]) kind.observers->release(l);
  }
}

}  // namespace quadmc::flight::lockstep::batch_detail
