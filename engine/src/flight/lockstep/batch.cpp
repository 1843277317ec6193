// One lockstep batch: the kernel steps every lane and works out, at its width, the Dryden filter
// with its memo of the altitude scales (Kernel::turbulence), the sample's Euler angles and motor
// outputs (StepIO::euler, motor) and the divergence checks' quick pass (StepIO::fine). The rest
// (controller, ground contact, the full checks, the rest of the per-step sample, observers) runs
// lane by lane on the scalar path's own code (sample.hpp), and what a
// configuration's lanes share (the gust speed, the turbulence draws, the reference, the desired
// velocity) once per group and step. Observers that can be observed at once (lane observers,
// flight.hpp: the runner's metrics) get the batch's arrays after each step instead of a sample
// per lane, and observers of no step (reads_steps) get neither.
#include "batch.hpp"

#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "../sample.hpp"
#include "batch_state.hpp"
#include "quadmc/flight/divergence.hpp"
#include "quadmc/flight/scenario.hpp"
#include "quadmc/model/motor.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::flight::lockstep {
namespace batch_detail {
namespace {

std::string failure_message(const Verdict& v, double t) {
  return std::string(v.what) + " = " + std::to_string(v.value) + " at t = " + std::to_string(t) +
         " s";
}

}  // namespace
// Every lane's turbulence for the step of length dt, by the kernel (Kernel::turbulence: the
// memo of the altitude scales, scales, step and inertial, the same operations lane by lane) with
// the group's draws.
void Batch::turbulence(double dt) {
  namespace tb = model::turbulence;
  for (int l = 0; l < B_; ++l)
    for (int i = 0; i < tb::kNormalsPerStep; ++i)
      arrays_.normals[i * B_ + l] = group_of(l).step.normals[i];
  kernel_.turbulence(
      k_, {arrays_.state, arrays_.rotation, arrays_.gust, arrays_.profile, arrays_.dryden_altitude,
           arrays_.normals, arrays_.dryden_state, arrays_.turbulence, dt});
  for (int l = 0; l < n_; ++l)
    for (int i = 0; i < 3; ++i) lane_[l].inputs.turbulence[i] = arrays_.turbulence[i * B_ + l];
}

// Lane l at rest on the ground at t = 0, with its constants, limits and switches in the arrays,
// and its observers sorted and told of the start.
void Batch::start(int l) {
  const double t = 0.0;
  if (l < n_) lane_[l].next_limit_check = lane_[l].run->limits.check_every;
  model::lanes::set_lane(k_, l, cfg(l), *plan(l).plant);
  observed_.maneuver_start[l] = cfg(l).scenario.maneuver_start;
  observed_.voltage_max[l] = cfg(l).motor.voltage_max;
  lane_[l].x = model::initial_state();
  scatter(l);
  lane_[l].R = model::rotation_of(lane_[l].x);
  set_rotation(l);
  set_euler(l);
  lane_[l].ground.rest_pose = lane_[l].x;
  const model::turbulence::State& ts0 = plan(l).ts0;
  const double s0[4] = {ts0.u, ts0.v, ts0.w1, ts0.w2};
  for (int i = 0; i < 4; ++i) arrays_.dryden_state[i * B_ + l] = s0[i];
  // No altitude scales yet: the kernel works every lane's out (a lane that never flies too) at
  // the first step.
  if (plan(l).turbulent) set_altitude(l, model::turbulence::AltitudeScales{});
  lane_[l].flying = l < n_;
  if (l >= n_) return;
  ++group_of(l).live;
  const LockstepRun& run = *lane_[l].run;
  arrays_.limit_sq[0 * B_ + l] = quick_limit_sq(run.limits.max_speed);
  arrays_.limit_sq[1 * B_ + l] = quick_limit_sq(run.limits.max_rate);
  arrays_.limit_sq[2 * B_ + l] = quick_limit_sq(run.limits.max_distance);
  model::lanes::set_factors(arrays_.factors, l, B_, run.factors);
  sort_observers(l);
  for (const Observer* o : run.observers)
    observed_.with_wind[l] = observed_.with_wind[l] || o->reads_wind();
  if (run.observers.empty()) return;
  guarded(l, t, [&] {
    detail::fill_sample(observed_.sample[l], *plan(l).plant, observed_.with_wind[l], t, lane_[l].x,
                        lane_[l].R, lane_[l].inputs, desired_velocity(cfg(l).scenario, t));
    for (Observer* o : run.observers) o->on_start(observed_.sample[l]);
  });
}

// The controller's update at t of every lane still flying (the command held until the next).
void Batch::update_controls(double t, bool ideal) {
  for (int m = 0; m < group_count_; ++m)
    if (groups_[m].live) groups_[m].ref = reference(groups_[m].plan->group->cfg->scenario, t);
  for (int l = 0; l < n_; ++l) {
    if (!lane_[l].flying) continue;
    gather(l);
    get_rotation(l);
    guarded(l, t, [&] {
      const control::Update up =
          control::update(plan(l).gains, lane_[l].controller,
                          detail::measure(lane_[l].x, lane_[l].R, euler(l)), group_of(l).ref, t);
      lane_[l].controller = up.state;
      lane_[l].inputs.rotor_speed_cmd = up.rotor_speed_cmd;
      for (int r = 0; r < kRotors; ++r) arrays_.command[r * B_ + l] = up.rotor_speed_cmd[r];
      if (ideal) {
        model::follow_command(cfg(l).motor, lane_[l].inputs.rotor_speed_cmd, lane_[l].x);
        for (int r = 0; r < kRotors; ++r)
          state(idx::rotor_speed + r, l) = lane_[l].x[idx::rotor_speed + r];
      }
    });
  }
  release_stopped();  // a lane the controller failed saw its last step before this one
  rest_stopped();
}

// Step n's inputs: each group's gust at the kernel's three stage times, its turbulence draws
// (every lane of a group the same: common random numbers) and the desired velocity at the step's
// end (a group with no lane left is skipped); the wind profile at the step's start, by the
// kernel; the turbulence held over the step.
void Batch::prepare_step(long n, const GroupPlan& shape) {
  for (int m = 0; m < group_count_; ++m)
    if (groups_[m].live) group_step(*groups_[m].plan, n, groups_[m].step);
  kernel_.profile(k_, arrays_.state + (idx::position + 1) * B_, arrays_.profile);
  for (int l = 0; l < B_; ++l)
    for (int i = 0; i < 3; ++i) arrays_.gust[i * B_ + l] = group_of(l).step.gust[i];
  if (shape.turbulent) turbulence(shape.dt);
}

// Lane l after the step that ended at t (its n + 1-th): ground contact, the divergence checks,
// its observers one by one, the verdict and the caller's limit.
void Batch::after_step(int l, long n, double t) {
  Outcome& out = *lane_[l].out;
  const LockstepRun& run = *lane_[l].run;
  out.steps = n + 1;
  // The state and rotation are copied out of the arrays only where something reads them (x and
  // R are brought up to date for the controller before its update).
  model::StateVector& x = lane_[l].x;
  const double y = state(idx::position + 1, l);
  const Contact contact = ground_contact(lane_[l].ground, y);
  if (contact == Contact::on_ground) {
    gather(l);
    hold_on_ground(lane_[l].ground, x);
    scatter(l);
    lane_[l].R = model::rotation_of(x);
    set_rotation(l);
    set_euler(l);
    const Eigen::Vector3d vb = model::velocity_body(x);
    const Eigen::Vector3d vi = lane_[l].R * vb;  // as fill_sample multiplies
    for (int i = 0; i < 3; ++i) arrays_.velocity_inertial[i * B_ + l] = vi[i];
  }
  const bool needs_state = contact != Contact::on_ground &&
                           (arrays_.quick_pass[l] == 0.0 || !observed_.one_by_one[l].empty());
  if (needs_state) {
    gather(l);
    get_rotation(l);
  }
  // The kernel's quick pass (of the state before a ground hold) stands for the check.
  Verdict verdict;
  if (contact == Contact::on_ground || arrays_.quick_pass[l] == 0.0)
    verdict = check_divergence(x, lane_[l].R, run.limits);
  if (verdict.status == Status::ok && contact == Contact::touched_down) {
    verdict = {Status::crashed, "altitude after lift-off [m]", y};
  }
  out.end_time = t;
  if (!observed_.one_by_one[l].empty()) {
    observe_one_by_one(l, t);
    if (!lane_[l].flying) return;
  }
  if (verdict.status != Status::ok) {
    out.status = verdict.status;
    out.message = failure_message(verdict, t);
    stop(l);
    return;
  }
  // The caller's limit at steps check_every, 2 check_every, ... (a count, not a modulo).
  const Limits& lim = run.limits;
  if (lim.should_stop && lim.check_every > 0 && n + 1 == lane_[l].next_limit_check) {
    lane_[l].next_limit_check += lim.check_every;
    if (lim.should_stop(lim.stop_ctx)) {
      out.status = Status::timeout;
      out.message = "stopped by the caller's limit at t = " + std::to_string(t) + " s";
      stop(l);
    }
  }
}

// After the last step (t): every lane's lane observers released, and a vehicle still resting on
// the ground, which flew nothing, not "ok".
void Batch::finish(double t) {
  for (int l = 0; l < n_; ++l) {
    if (!observed_.released[l])
      for (LaneKind& kind : observed_.kinds)
        if (kind.lanes[l]) kind.observers->release(l);
    observed_.released[l] = true;
    if (!lane_[l].flying) continue;
    Outcome& out = *lane_[l].out;
    out.end_time = t;
    if (out.status == Status::ok && lane_[l].ground.on_ground) {
      out.status = Status::grounded;
      out.message =
          "never left the ground in " + std::to_string(t) + " s (thrust never exceeded the weight)";
    }
  }
}

void Batch::fly() {
  const GroupPlan& shape = *groups_[0].plan;  // every group fits it
  const double dt = shape.dt;
  double t = 0.0;
  for (int l = 0; l < B_; ++l) start(l);
  observe_lanes();
  rest_stopped();
  StepIO io{arrays_.state,
            arrays_.rotation,
            arrays_.euler,
            arrays_.motor,
            arrays_.quick_pass,
            arrays_.limit_sq,
            arrays_.command,
            arrays_.turbulence,
            arrays_.factors,
            arrays_.profile,
            arrays_.gust,
            0.0,
            dt,
            arrays_.velocity_inertial};
  for (long n = 0; n < shape.n_steps; ++n) {
    int live = 0;
    for (int m = 0; m < group_count_; ++m) live += groups_[m].live;
    if (live == 0) break;
    t = static_cast<double>(n) * dt;
    if (n % shape.ratio == 0) update_controls(t, shape.ideal);
    prepare_step(n, shape);
    io.t = t;
    if (shape.dopri5) {  // width 1 (lockstep_lanes)
      guarded(0, t, [&] {
        model::lanes::dopri5_step(kernel_, k_, plan(0).plant->wind, cfg(0).integrator, io);
      });
    } else {
      kernel_.step(k_, io);
    }
    t = static_cast<double>(n + 1) * dt;
    for (int l = 0; l < n_; ++l)
      if (lane_[l].flying) after_step(l, n, t);
    if (!observed_.kinds.empty()) {
      lane_values(t);
      observe_step(t);
    }
    rest_stopped();
  }
  finish(t);
}

}  // namespace batch_detail

void fly_batch(std::span<const LaneRun> slots, const Kernel& kernel, int B) {
  try {
    auto batch = std::make_unique<batch_detail::Batch>(slots, kernel, B);
    batch->fly();
  } catch (const std::exception& e) {  // allocation: every run of the batch fails
    for (const auto& s : slots) {
      Outcome& o = s.plan->out[s.run];
      o.status = Status::error;
      o.message = error_message(e.what(), o.end_time);
    }
  }
  for (const auto& s : slots) s.plan->out[s.run].batch_runs = static_cast<int>(slots.size());
}

}  // namespace quadmc::flight::lockstep
