#pragma once
// A configuration's plan for the lockstep batches (internal to the flight module): what is worked
// out once for its runs, and what every lane of it shares at a step.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "quadmc/control/gains.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/model/plant.hpp"
#include "quadmc/model/turbulence.hpp"
#include "quadmc/random/stream.hpp"

namespace quadmc::flight::lockstep {

// A configuration's runs and what is worked out once for them.
struct GroupPlan {
  const LockstepGroup* group = nullptr;
  Outcome* out = nullptr;  // one per run of the group
  std::unique_ptr<model::Plant> plant;
  control::Gains gains;
  double dt = 0.0;
  long ratio = 1, n_steps = 0;
  bool ideal = false, feedforward = false, turbulent = false;
  bool dopri5 = false;  // cfg.integrator.kind: dopri5 flies at width 1 only
  std::string error;    // not empty: the configuration cannot be flown (every run fails with it)
  // The group's turbulence stream after the stationary start, and that start.
  random::Stream rng{0, 0, random::Purpose::turbulence};
  model::turbulence::State ts0;
  // Whether the group's runs fly in more than one batch (batches fly one after another, each
  // from step 0). Then the first batch to reach a step keeps what every lane of the group shares
  // there, and later batches read it: the normals (turbulence::kNormalsPerStep a step) and the
  // wind path (kSharedPathPerStep a step: the gust speed at the kernel's three stage times, then
  // the desired velocity at the step's end).
  bool shared = false;
  std::vector<double> normals, path;
  // The last step's end time t + dt and its gust speed: the next step's start n dt is often the
  // same double, whose gust speed is then known (MeanWind::gust_speed is a function of it).
  double end_t = -1.0, end_gust = 0.0;

  // Whether runs of `o` may share a batch with runs of this group: the same steps, the same
  // control instants, the same kernel branches and the same per-step work.
  bool fits(const GroupPlan& o) const {
    return dt == o.dt && ratio == o.ratio && n_steps == o.n_steps && ideal == o.ideal &&
           feedforward == o.feedforward && turbulent == o.turbulent && dopri5 == o.dopri5;
  }
};

// `what` at flight time t, as a failed run's message says it.
std::string error_message(const char* what, double t);

// Works out the plan of `g`; `error` names what is wrong with its configuration.
void plan_group(GroupPlan& p);

// What every lane of a group shares at step n (t = n dt).
struct GroupStep {
  double normals[model::turbulence::kNormalsPerStep] = {};  // its turbulence draws (if turbulent)
  double gust[3] = {};                                // MeanWind::gust_speed at t, t + dt/2, t + dt
  Eigen::Vector3d desired = Eigen::Vector3d::Zero();  // desired_velocity at (n + 1) dt
};

// Step n's GroupStep of plan p's group, worked out as one run flown alone works it out, or read
// from p when an earlier batch of a shared group did. Steps come in order, from 0, per batch.
void group_step(GroupPlan& p, long n, GroupStep& s);

}  // namespace quadmc::flight::lockstep
