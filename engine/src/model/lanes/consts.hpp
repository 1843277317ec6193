#pragma once
// The lanes' constants from a configuration (the baseline side of the kernel). Kept out of
// kernel.hpp, which the per-instruction-set translation units include and which must not pull in
// shared inline code.

#include "kernel.hpp"
#include "quadmc/config/params.hpp"
#include "quadmc/model/plant.hpp"

namespace quadmc::model::lanes {

// What the kernel needs from `cfg` in lane `lane` of `k`, the batch-wide values (ideal,
// feedforward) too, which the caller keeps equal across lanes.
void set_lane(Consts& k, int lane, const FlightConfig& cfg, const Plant& plant);
// `cfg` in every lane.
Consts consts_of(const FlightConfig& cfg, const Plant& plant);
// Only the motor law's constants (motor `m` on vehicle `v`), in lane `lane`.
void set_motor_lane(Consts& k, int lane, const Motor& m, const Vehicle& v);

// The factor switches `f` of lane `lane` in a batch of `width` lanes: factors[i * width + lane]
// is 1 or 0 for Factor i.
void set_factors(double* factors, int lane, int width, const Factors& f);

}  // namespace quadmc::model::lanes
