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
    for (int i = 0; i < tb::kNormalsPerStep; ++i) normals_[i * B_ + l] = mem(l).step.normals[i];
  kernel_.turbulence(k_, {x_, rot_, gust_, profile_, alt_, normals_, tstate_, turb_, dt});
  for (int l = 0; l < n_; ++l)
    for (int i = 0; i < 3; ++i) u_[l].turbulence[i] = turb_[i * B_ + l];
}

void Batch::fly() {
  const GroupPlan& shape = *member_[0].plan;  // every member fits it
  const double dt = shape.dt;
  const long ratio = shape.ratio, n_steps = shape.n_steps;
  const bool turbulent = shape.turbulent, ideal = shape.ideal;
  double t = 0.0;

  for (int l = 0; l < B_; ++l) {
    if (l < n_) next_check_[l] = run_[l]->limits.check_every;
    set_lane(k_, l, cfg(l), *plan(l).plant);
    maneuver_start_[l] = cfg(l).scenario.maneuver_start;
    voltage_max_[l] = cfg(l).motor.voltage_max;
    xs_[l] = model::initial_state();
    scatter(l);
    R_[l] = model::rotation_of(xs_[l]);
    set_rotation(l);
    set_euler(l);
    ground_[l].rest_pose = xs_[l];
    const model::turbulence::State& ts0 = plan(l).ts0;
    const double s0[4] = {ts0.u, ts0.v, ts0.w1, ts0.w2};
    for (int i = 0; i < 4; ++i) tstate_[i * B_ + l] = s0[i];
    // No altitude scales yet, as the scalar loop starts: the kernel works every lane's out (a
    // lane that never flies too) at the first step.
    if (turbulent) set_altitude(l, model::turbulence::AltitudeScales{});
    alive_[l] = l < n_;
    if (l >= n_) continue;
    ++mem(l).live;
    const Limits& lim = run_[l]->limits;
    limit_sq_[0 * B_ + l] = quick_limit_sq(lim.max_speed);
    limit_sq_[1 * B_ + l] = quick_limit_sq(lim.max_rate);
    limit_sq_[2 * B_ + l] = quick_limit_sq(lim.max_distance);
    const Factors& f = run_[l]->factors;
    fac_[0 * B_ + l] = f.centripetal ? 1.0 : 0.0;
    fac_[1 * B_ + l] = f.gyro ? 1.0 : 0.0;
    fac_[2 * B_ + l] = f.drag ? 1.0 : 0.0;
    fac_[3 * B_ + l] = f.wind ? 1.0 : 0.0;
    fac_[4 * B_ + l] = f.rotor_inertia ? 1.0 : 0.0;
    sort_observers(l);
    for (const Observer* o : run_[l]->observers) with_wind_[l] = with_wind_[l] || o->reads_wind();
    if (!run_[l]->observers.empty()) {
      guarded(l, t, [&] {
        detail::fill_sample(sample_[l], *plan(l).plant, with_wind_[l], t, xs_[l], R_[l], u_[l],
                            desired_velocity(cfg(l).scenario, t));
        for (Observer* o : run_[l]->observers) o->on_start(sample_[l]);
      });
    }
  }

  observe_lanes();
  rest_stopped();

  StepIO io{x_,    rot_, euler_,   motor_, fine_, limit_sq_, cmd_,
            turb_, fac_, profile_, gust_,  0.0,   dt,        velocity_inertial_};
  model::Outputs motors;  // a lane's motor outputs from the kernel
  for (long n = 0; n < n_steps; ++n) {
    int live = 0;
    for (int m = 0; m < members_; ++m) live += member_[m].live;
    if (live == 0) break;
    t = static_cast<double>(n) * dt;
    if (n % ratio == 0) {
      for (int m = 0; m < members_; ++m)
        if (member_[m].live) member_[m].ref = reference(member_[m].plan->group->cfg->scenario, t);
      for (int l = 0; l < n_; ++l) {
        if (!alive_[l]) continue;
        gather(l);
        get_rotation(l);
        guarded(l, t, [&] {
          const control::Update up = control::update(
              plan(l).gains, cs_[l], detail::measure(xs_[l], R_[l], euler(l)), mem(l).ref, t);
          cs_[l] = up.state;
          u_[l].rotor_speed_cmd = up.rotor_speed_cmd;
          for (int r = 0; r < kRotors; ++r) cmd_[r * B_ + l] = up.rotor_speed_cmd[r];
          if (ideal) {
            model::follow_command(cfg(l).motor, u_[l].rotor_speed_cmd, xs_[l]);
            for (int r = 0; r < kRotors; ++r)
              X(idx::rotor_speed + r, l) = xs_[l][idx::rotor_speed + r];
          }
        });
      }
      release_stopped();  // a lane the controller failed saw its last step before this one
      rest_stopped();
    }
    // Each group's gust at the kernel's three stage times, its turbulence draws (every lane of
    // a group the same: common random numbers) and the desired velocity at the step's end. A
    // group with no lane left is skipped.
    for (int m = 0; m < members_; ++m)
      if (member_[m].live) group_step(*member_[m].plan, n, member_[m].step);
    // The wind profile at the step's start, for the turbulence and the kernel's first stage,
    // worked out by the kernel's instruction set (MeanWind::profile_factor's operations).
    kernel_.profile(k_, x_ + (idx::position + 1) * B_, profile_);
    for (int l = 0; l < B_; ++l)
      for (int i = 0; i < 3; ++i) gust_[i * B_ + l] = mem(l).step.gust[i];
    if (turbulent) turbulence(dt);

    io.t = t;
    kernel_.step(k_, io);
    t = static_cast<double>(n + 1) * dt;

    for (int l = 0; l < n_; ++l) {
      if (!alive_[l]) continue;
      Outcome& out = *out_[l];
      const LockstepRun& run = *run_[l];
      out.steps = n + 1;
      // The state and rotation are copied out of the arrays only where something reads them
      // (xs_ and R_ are brought up to date for the controller before its update).
      model::StateVector& x = xs_[l];
      const double y = X(idx::position + 1, l);
      const Contact contact = ground_contact(ground_[l], y);
      if (contact == Contact::on_ground) {
        gather(l);
        hold_on_ground(ground_[l], x);
        scatter(l);
        R_[l] = model::rotation_of(x);
        set_rotation(l);
        set_euler(l);
        const Eigen::Vector3d vb = model::velocity_body(x);
        const Eigen::Vector3d vi = R_[l] * vb;  // as fill_sample multiplies
        for (int i = 0; i < 3; ++i) velocity_inertial_[i * B_ + l] = vi[i];
      }
      const bool needs_state =
          contact != Contact::on_ground && (fine_[l] == 0.0 || !step_observers_[l].empty());
      if (needs_state) {
        gather(l);
        get_rotation(l);
      }
      // The kernel's quick pass (of the state before a ground hold) stands for the check.
      Verdict verdict;
      if (contact == Contact::on_ground || fine_[l] == 0.0)
        verdict = check_divergence(x, R_[l], run.limits);
      if (verdict.status == Status::ok && contact == Contact::touched_down) {
        verdict = {Status::crashed, "altitude after lift-off [m]", y};
      }
      out.end_time = t;
      if (!step_observers_[l].empty()) {
        guarded(l, t, [&] {
          // The ground holds no rotor speed, so the kernel's outputs are those of x.
          for (int r = 0; r < kRotors; ++r) {
            motors.motor_voltage[r] = motor_[r * B_ + l];
            motors.motor_current[r] = motor_[(4 + r) * B_ + l];
          }
          detail::fill_sample(sample_[l], *plan(l).plant, with_wind_[l], t, x, R_[l], u_[l],
                              mem(l).step.desired, motors, euler(l));
          for (Observer* o : step_observers_[l]) o->on_step(sample_[l]);
        });
        if (!alive_[l]) continue;
      }
      if (verdict.status != Status::ok) {
        out.status = verdict.status;
        out.message = failure_message(verdict, t);
        stop(l);
        continue;
      }
      // The caller's limit at steps check_every, 2 check_every, ... (a count, not a modulo).
      const Limits& lim = run.limits;
      if (lim.should_stop && lim.check_every > 0 && n + 1 == next_check_[l]) {
        next_check_[l] += lim.check_every;
        if (lim.should_stop(lim.stop_ctx)) {
          out.status = Status::timeout;
          out.message = "stopped by the caller's limit at t = " + std::to_string(t) + " s";
          stop(l);
        }
      }
    }
    if (!kinds_.empty()) {
      lane_values(t);
      observe_step(t);
    }
    rest_stopped();
  }
  for (int l = 0; l < n_; ++l) {
    if (!released_[l])
      for (LaneKind& kind : kinds_)
        if (kind.lanes[l]) kind.observers->release(l);
    released_[l] = true;
    if (!alive_[l]) continue;
    Outcome& out = *out_[l];
    out.end_time = t;
    // A vehicle still resting on the ground at the end flew nothing: not "ok".
    if (out.status == Status::ok && ground_[l].on_ground) {
      out.status = Status::grounded;
      out.message =
          "never left the ground in " + std::to_string(t) + " s (thrust never exceeded the weight)";
    }
  }
}

}  // namespace batch_detail

void fly_batch(std::span<const Slot> slots, const Kernel& kernel, int B) {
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
