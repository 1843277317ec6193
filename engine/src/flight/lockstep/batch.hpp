#pragma once
// One lockstep batch (internal to the flight module): at most B runs, possibly of several
// configurations (groups) whose shape agrees, flown step by step with the kernel, each lane with
// its group's plant, gains, scenario and turbulence stream.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kernel.hpp"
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
  std::string error;  // not empty: the configuration cannot be flown (every run fails with it)
  // The group's turbulence draws, shared by the batches its runs fly in (batches fly one after
  // another, each from step 0): the stream after the stationary start, that start, and the
  // normals of the steps drawn so far (turbulence::kNormalsPerStep a step, step by step).
  random::Stream rng{0, 0, random::Purpose::turbulence};
  model::turbulence::State ts0;
  std::vector<double> normals;

  // Whether runs of `o` may share a batch with runs of this group: the same steps, the same
  // control instants, the same kernel branches and the same per-step work.
  bool fits(const GroupPlan& o) const {
    return dt == o.dt && ratio == o.ratio && n_steps == o.n_steps && ideal == o.ideal &&
           feedforward == o.feedforward && turbulent == o.turbulent;
  }
};

// Works out the plan of `g`; `error` names what is wrong with its configuration.
void plan_group(GroupPlan& p);

// A lane's run: run `run` of group `plan`.
struct Slot {
  GroupPlan* plan;
  std::size_t run;
};

// Flies the slots (at most `B`, every plan fitting the first) in lockstep with `kernel` (one
// instruction set at width B), writing each slot's outcome and its batch_runs. Never throws: an
// observer's exception fails its run, an allocation failure every run of the batch.
void fly_batch(std::span<const Slot> slots, const Kernel& kernel, int B);

}  // namespace quadmc::flight::lockstep
