#include "quadmc/flight/lockstep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "lockstep/consts.hpp"
#include "lockstep/kernel.hpp"
#include "quadmc/control/controller.hpp"
#include "quadmc/flight/divergence.hpp"
#include "quadmc/flight/ground.hpp"
#include "quadmc/flight/scenario.hpp"
#include "quadmc/model/motor.hpp"
#include "quadmc/model/rotation.hpp"
#include "quadmc/model/turbulence.hpp"
#include "quadmc/model/wind.hpp"
#include "sample.hpp"

namespace quadmc::flight {
namespace {

namespace idx = model::idx;
constexpr int kMaxLanes = 8;

std::string failure_message(const Verdict& v, double t) {
  return std::string(v.what) + " = " + std::to_string(v.value) + " at t = " + std::to_string(t) +
         " s";
}

std::string error_message(const char* what, double t) {
  return std::string(what) + " (at t = " + std::to_string(t) + " s)";
}

// One batch of at most B runs; the lanes past runs.size() rest on the ground unobserved.
class Batch {
 public:
  Batch(const FlightConfig& cfg, const model::Plant& plant, const lockstep::Consts& k,
        lockstep::StepFn fn, int B, std::span<const LockstepRun> runs,
        const random::Stream* turbulence, Outcome* out)
      : cfg_(cfg),
        plant_(plant),
        k_(k),
        fn_(fn),
        B_(B),
        n_(static_cast<int>(runs.size())),
        runs_(runs),
        out_(out) {
    if (turbulence) rng_ = *turbulence;
    has_rng_ = turbulence != nullptr;
  }

  void fly();

 private:
  double& X(int i, int l) { return x_[i * B_ + l]; }
  void gather(int l) {
    for (int i = 0; i < idx::size; ++i) xs_[l][i] = X(i, l);
  }
  void scatter(int l) {
    for (int i = 0; i < idx::size; ++i) X(i, l) = xs_[l][i];
  }
  // The lane stops: no more observers, and its state rests (finite, whatever it was).
  void stop(int l) {
    alive_[l] = false;
    xs_[l] = model::initial_state();
    scatter(l);
    for (int r = 0; r < kRotors; ++r) cmd_[r * B_ + l] = 0.0;
    for (int i = 0; i < 3; ++i) turb_[i * B_ + l] = 0.0;
  }
  void fail(int l, const char* what, double t) {
    out_[l].status = Status::error;
    out_[l].end_time = t;
    out_[l].message = error_message(what, t);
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

  const FlightConfig& cfg_;
  const model::Plant& plant_;
  const lockstep::Consts& k_;
  lockstep::StepFn fn_;
  int B_, n_;
  std::span<const LockstepRun> runs_;
  Outcome* out_;
  random::Stream rng_{0, 0, random::Purpose::turbulence};
  bool has_rng_ = false;

  alignas(64) double x_[idx::size * kMaxLanes] = {};
  alignas(64) double rot_[9 * kMaxLanes] = {};
  alignas(64) double cmd_[kRotors * kMaxLanes] = {};
  alignas(64) double turb_[3 * kMaxLanes] = {};
  alignas(64) double fac_[5 * kMaxLanes] = {};
  model::StateVector xs_[kMaxLanes];
  Eigen::Matrix3d R_[kMaxLanes];
  model::Inputs u_[kMaxLanes];
  control::ControllerState cs_[kMaxLanes];
  GroundState ground_[kMaxLanes];
  model::turbulence::State ts_[kMaxLanes];
  model::turbulence::AltitudeScales altitude_[kMaxLanes];
  alignas(64) double profile_[kMaxLanes] = {};
  StepSample sample_[kMaxLanes];
  bool with_wind_[kMaxLanes] = {};
  bool alive_[kMaxLanes] = {};
};

void Batch::fly() {
  double t = 0.0;
  long ratio = 1, n_steps = 0;
  control::Gains gains;
  const bool turbulent = cfg_.wind.turbulence.enabled;
  try {
    gains = control::resolve_gains(cfg_.controller, cfg_.vehicle);
    ratio = control_ratio(cfg_);
    n_steps = scenario_steps(cfg_);
    if (turbulent && !has_rng_) {
      throw std::invalid_argument("wind.turbulence.enabled but no turbulence stream was given");
    }
  } catch (const std::exception& e) {
    for (int l = 0; l < n_; ++l) {
      out_[l].status = Status::error;
      out_[l].message = error_message(e.what(), t);
    }
    return;
  }
  const double dt = cfg_.integrator.dt;

  model::turbulence::State ts0;
  if (turbulent) ts0 = model::turbulence::stationary_start(rng_);
  for (int l = 0; l < B_; ++l) {
    xs_[l] = model::initial_state();
    scatter(l);
    R_[l] = model::rotation_of(xs_[l]);
    ground_[l].rest_pose = xs_[l];
    ts_[l] = ts0;
    alive_[l] = l < n_;
    if (l >= n_) continue;
    const Factors& f = runs_[l].factors;
    fac_[0 * B_ + l] = f.centripetal ? 1.0 : 0.0;
    fac_[1 * B_ + l] = f.gyro ? 1.0 : 0.0;
    fac_[2 * B_ + l] = f.drag ? 1.0 : 0.0;
    fac_[3 * B_ + l] = f.wind ? 1.0 : 0.0;
    fac_[4 * B_ + l] = f.rotor_inertia ? 1.0 : 0.0;
    for (const Observer* o : runs_[l].observers) with_wind_[l] = with_wind_[l] || o->reads_wind();
    if (!runs_[l].observers.empty()) {
      guarded(l, t, [&] {
        detail::fill_sample(sample_[l], plant_, with_wind_[l], t, xs_[l], R_[l], u_[l],
                            desired_velocity(cfg_.scenario, t));
        for (Observer* o : runs_[l].observers) o->on_start(sample_[l]);
      });
    }
  }

  lockstep::StepIO io{x_, rot_, cmd_, turb_, fac_, profile_, 0.0, dt, {0.0, 0.0, 0.0}};
  const bool ideal = cfg_.motor.model == MotorModel::ideal;
  for (long n = 0; n < n_steps; ++n) {
    int live = 0;
    for (int l = 0; l < n_; ++l) live += alive_[l] ? 1 : 0;
    if (live == 0) break;
    t = static_cast<double>(n) * dt;
    if (n % ratio == 0) {
      const control::Reference ref = reference(cfg_.scenario, t);
      for (int l = 0; l < n_; ++l) {
        if (!alive_[l]) continue;
        guarded(l, t, [&] {
          const control::Update up =
              control::update(gains, cs_[l], detail::measure(xs_[l], R_[l]), ref, t);
          cs_[l] = up.state;
          u_[l].rotor_speed_cmd = up.rotor_speed_cmd;
          for (int r = 0; r < kRotors; ++r) cmd_[r * B_ + l] = up.rotor_speed_cmd[r];
          if (ideal) {
            model::follow_command(cfg_.motor, u_[l].rotor_speed_cmd, xs_[l]);
            for (int r = 0; r < kRotors; ++r)
              X(idx::rotor_speed + r, l) = xs_[l][idx::rotor_speed + r];
          }
        });
      }
    }
    // The wind profile at the step's start, for the turbulence and the kernel's first stage.
    const double gust0 = plant_.wind.gust_speed(t);
    for (int l = 0; l < B_; ++l) profile_[l] = plant_.wind.profile_factor(X(idx::position + 1, l));
    if (turbulent) {
      // Held over the step; one draw for every lane (the same stream, common random numbers).
      double normals[model::turbulence::kNormalsPerStep];
      model::turbulence::draw_normals(rng_, normals);
      for (int l = 0; l < n_; ++l) {
        if (!alive_[l]) continue;
        const model::StateVector& x = xs_[l];
        const double y = x[idx::position + 1];
        // MeanWind::at(t, y), its profile factor worked out above.
        const Eigen::Vector3d mean = (gust0 * profile_[l]) * plant_.wind.direction();
        const Eigen::Vector3d v_rel = R_[l] * model::velocity_body(x) - mean;
        const model::turbulence::Scales sc =
            model::turbulence::scales(cfg_.wind.turbulence, y, v_rel.norm(), altitude_[l]);
        ts_[l] = model::turbulence::step(ts_[l], sc, dt, normals);
        u_[l].turbulence = model::turbulence::inertial(ts_[l], sc, plant_.wind.direction());
        for (int i = 0; i < 3; ++i) turb_[i * B_ + l] = u_[l].turbulence[i];
      }
    }

    io.t = t;
    io.gust[0] = gust0;
    io.gust[1] = plant_.wind.gust_speed(t + 0.5 * dt);
    io.gust[2] = plant_.wind.gust_speed(t + dt);
    fn_(k_, io);
    t = static_cast<double>(n + 1) * dt;
    const Eigen::Vector3d desired = desired_velocity(cfg_.scenario, t);

    for (int l = 0; l < n_; ++l) {
      if (!alive_[l]) continue;
      Outcome& out = out_[l];
      const LockstepRun& run = runs_[l];
      out.steps = n + 1;
      gather(l);
      model::StateVector& x = xs_[l];
      const Contact contact = apply_ground_contact(ground_[l], x);
      if (contact == Contact::on_ground) {
        scatter(l);
        R_[l] = model::rotation_of(x);
      } else {
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) R_[l](i, j) = rot_[(3 * i + j) * B_ + l];
      }
      Verdict verdict = check_divergence(x, R_[l], run.limits);
      if (verdict.status == Status::ok && contact == Contact::touched_down) {
        verdict = {Status::crashed, "altitude after lift-off [m]", x[idx::position + 1]};
      }
      out.end_time = t;
      if (!run.observers.empty()) {
        guarded(l, t, [&] {
          detail::fill_sample(sample_[l], plant_, with_wind_[l], t, x, R_[l], u_[l], desired);
          for (Observer* o : run.observers) o->on_step(sample_[l]);
        });
        if (!alive_[l]) continue;
      }
      if (verdict.status != Status::ok) {
        out.status = verdict.status;
        out.message = failure_message(verdict, t);
        stop(l);
        continue;
      }
      const Limits& lim = run.limits;
      if (lim.should_stop && lim.check_every > 0 && (n + 1) % lim.check_every == 0 &&
          lim.should_stop(lim.stop_ctx)) {
        out.status = Status::timeout;
        out.message = "stopped by the caller's limit at t = " + std::to_string(t) + " s";
        stop(l);
      }
    }
  }
  for (int l = 0; l < n_; ++l) {
    if (!alive_[l]) continue;
    out_[l].end_time = t;
    // A vehicle still resting on the ground at the end flew nothing: not "ok".
    if (out_[l].status == Status::ok && ground_[l].on_ground) {
      out_[l].status = Status::grounded;
      out_[l].message =
          "never left the ground in " + std::to_string(t) + " s (thrust never exceeded the weight)";
    }
  }
}

}  // namespace

int lockstep_lanes(const FlightConfig& cfg, Simd simd) {
  const bool batched =
      simd != Simd::scalar && simd_supported(simd) && cfg.integrator.kind == IntegratorKind::rk4;
  return batched ? simd_lanes(simd) : 1;
}

std::vector<Outcome> fly_lockstep(const FlightConfig& cfg, std::span<const LockstepRun> runs,
                                  const random::Stream* turbulence, Simd simd, int lanes) {
  std::vector<Outcome> out(runs.size());
  const bool batched = lockstep_lanes(cfg, simd) > 1;  // every kernel level has 2 lanes or more
  if (!batched) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      random::Stream rng =
          turbulence ? *turbulence : random::Stream(0, 0, random::Purpose::turbulence);
      out[i] =
          fly(cfg, runs[i].factors, turbulence ? &rng : nullptr, runs[i].observers, runs[i].limits);
    }
    return out;
  }
  const int B = lanes > 0 ? lanes : simd_lanes(simd);
  const lockstep::StepFn fn = lockstep::step_function(simd, B);
  if (fn == nullptr) {
    for (auto& o : out) {
      o.status = Status::error;
      o.message = "lockstep: no kernel of " + std::to_string(B) + " lanes (1, 2, 4 or 8)";
    }
    return out;
  }
  const model::Plant plant(cfg);
  const lockstep::Consts k = lockstep::consts_of(cfg, plant);
  for (std::size_t first = 0; first < runs.size(); first += static_cast<std::size_t>(B)) {
    const std::size_t count = std::min<std::size_t>(B, runs.size() - first);
    Outcome* o = out.data() + first;
    try {
      auto batch =
          std::make_unique<Batch>(cfg, plant, k, fn, B, runs.subspan(first, count), turbulence, o);
      batch->fly();
    } catch (const std::exception& e) {
      for (std::size_t l = 0; l < count; ++l) {
        o[l].status = Status::error;
        o[l].message = error_message(e.what(), o[l].end_time);
      }
    }
    for (std::size_t l = 0; l < count; ++l) {
      try {
        for (Observer* obs : runs[first + l].observers) obs->on_finish(o[l]);
      } catch (const std::exception& e) {
        o[l].status = Status::error;
        o[l].message = std::string("observer on_finish: ") + e.what();
      } catch (...) {
        o[l].status = Status::error;
        o[l].message = "observer on_finish: unknown exception";
      }
    }
  }
  return out;
}

}  // namespace quadmc::flight
