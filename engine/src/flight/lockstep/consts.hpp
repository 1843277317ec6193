#pragma once
// The baseline side of the lockstep kernel (lockstep.cpp): its constants from a configuration and
// the kernel of a level and width. Kept out of kernel.hpp, which the per-instruction-set
// translation units include and which must not pull in shared inline code.

#include "kernel.hpp"
#include "quadmc/config/params.hpp"
#include "quadmc/flight/lockstep.hpp"
#include "quadmc/model/plant.hpp"

namespace quadmc::flight::lockstep {

// What the kernel needs from `cfg`, in the scalar model's arithmetic, in lane `lane` of `k`; the
// batch-wide values (ideal, feedforward) too, which the caller keeps equal across lanes.
void set_lane(Consts& k, int lane, const FlightConfig& cfg, const model::Plant& plant);
// `cfg` in every lane.
Consts consts_of(const FlightConfig& cfg, const model::Plant& plant);

// The kernel of `s` (not scalar) for `lanes` lanes (1, 2, 4, 8); null functions otherwise.
Kernel kernel(Simd s, int lanes);

}  // namespace quadmc::flight::lockstep
