#include "group_plan.hpp"

#include <exception>
#include <stdexcept>

#include "quadmc/flight/flight.hpp"
#include "quadmc/flight/scenario.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::flight::lockstep {

std::string error_message(const char* what, double t) {
  return std::string(what) + " (at t = " + std::to_string(t) + " s)";
}

void plan_group(GroupPlan& p) {
  const FlightConfig& cfg = *p.group->cfg;
  try {
    p.plant = std::make_unique<model::Plant>(cfg);
    p.gains = control::resolve_gains(cfg.controller, cfg.vehicle);
    p.ratio = control_ratio(cfg);
    p.n_steps = scenario_steps(cfg);
    p.dt = cfg.integrator.dt;
    p.ideal = cfg.motor.model == MotorModel::ideal;
    p.feedforward = cfg.motor.speed_feedforward;
    p.turbulent = cfg.wind.turbulence.enabled;
    p.dopri5 = cfg.integrator.kind == IntegratorKind::dopri5;
    if (p.turbulent && !p.group->turbulence)
      throw std::invalid_argument("wind.turbulence.enabled but no turbulence stream was given");
    if (p.turbulent) {  // as flight::fly draws them: the stationary start, then step by step
      p.rng = *p.group->turbulence;
      p.ts0 = model::turbulence::stationary_start(p.rng);
    }
  } catch (const std::exception& e) {
    p.error = error_message(e.what(), 0.0);
  }
}

namespace {

// Step n's values worked out afresh, with the times and the operations of Batch::fly before
// the path was shared (t = n dt, the stages at t + dt/2 and t + dt, the end at (n + 1) dt).
void work_out(GroupPlan& p, long n, GroupStep& s) {
  const double dt = p.dt;
  const double t = static_cast<double>(n) * dt;
  const model::MeanWind& wind = p.plant->wind;
  s.gust[0] = t == p.end_t ? p.end_gust : wind.gust_speed(t);
  s.gust[1] = wind.gust_speed(t + 0.5 * dt);
  p.end_t = t + dt;
  s.gust[2] = p.end_gust = wind.gust_speed(p.end_t);
  s.desired = desired_velocity(p.group->cfg->scenario, static_cast<double>(n + 1) * dt);
  // The stream gives step k's normals as its k-th draws: every batch gets what one run flown
  // alone draws.
  if (p.turbulent) model::turbulence::draw_normals(p.rng, s.normals);
}

}  // namespace

void group_step(GroupPlan& p, long n, GroupStep& s) {
  if (!p.shared) {
    work_out(p, n, s);
    return;
  }
  constexpr int k = model::turbulence::kNormalsPerStep;
  const std::size_t at = static_cast<std::size_t>(n);
  if (p.path.empty()) {
    p.path.reserve(static_cast<std::size_t>(p.n_steps) * kSharedPathPerStep);
    if (p.turbulent) p.normals.reserve(static_cast<std::size_t>(p.n_steps) * k);
  }
  // An earlier batch stopped before step n (all its lanes failed): draw on from there.
  while (p.path.size() <= at * kSharedPathPerStep) {
    const long m = static_cast<long>(p.path.size() / kSharedPathPerStep);
    work_out(p, m, s);
    p.path.insert(p.path.end(), s.gust, s.gust + 3);
    p.path.insert(p.path.end(), s.desired.data(), s.desired.data() + 3);
    if (p.turbulent) p.normals.insert(p.normals.end(), s.normals, s.normals + k);
  }
  const double* w = p.path.data() + at * kSharedPathPerStep;
  for (int i = 0; i < 3; ++i) s.gust[i] = w[i];
  s.desired = Eigen::Vector3d(w[3], w[4], w[5]);
  if (p.turbulent)
    for (int i = 0; i < k; ++i) s.normals[i] = p.normals[at * k + static_cast<std::size_t>(i)];
}

}  // namespace quadmc::flight::lockstep
