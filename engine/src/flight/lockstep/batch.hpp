#pragma once
// One lockstep batch (internal to the flight module): at most B runs, possibly of several
// configurations (groups) whose shape agrees, flown step by step with the kernel, each lane with
// its group's plant, gains, scenario and turbulence stream.

#include <span>

#include "group_plan.hpp"
#include "kernel.hpp"

namespace quadmc::flight::lockstep {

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
