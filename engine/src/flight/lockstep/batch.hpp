#pragma once
// One lockstep batch (internal to the flight module): at most B runs, possibly of several
// configurations (groups) whose shape agrees, flown step by step with the model's kernel, each
// lane with its group's plant, gains, scenario and turbulence stream. A batch of one run at
// width 1 is the scalar flight (flight::fly).

#include <span>

#include "../../model/lanes/kernel.hpp"
#include "../../model/lanes/scalar.hpp"
#include "group_plan.hpp"
#include "quadmc/flight/lockstep.hpp"

namespace quadmc::flight::lockstep {

using model::lanes::Kernel;
using model::lanes::kMaxLanes;
using model::lanes::scalar_kernel;
using model::lanes::StepIO;
using model::lanes::TurbulenceIO;

// A lane's run: run `run` of group `plan`.
struct LaneRun {
  GroupPlan* plan;
  std::size_t run;
};

// The kernel of `s` (not scalar) for `lanes` lanes (1, 2, 4, 8); null functions otherwise.
Kernel kernel_of(Simd s, int lanes);

// Flies the runs (at most `B`, every plan fitting the first) in lockstep with `kernel` (one
// instruction set at width B), writing each run's outcome and its batch_runs. Never throws: an
// observer's exception fails its run, an allocation failure every run of the batch.
void fly_batch(std::span<const LaneRun> runs, const Kernel& kernel, int B);

}  // namespace quadmc::flight::lockstep
