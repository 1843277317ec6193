#pragma once
// The scalar path: the kernel at width 1 of the baseline (sse2) build, which model::derivative,
// model::step, the motor functions and the flight of one run all use, and the integrators that
// step it one flight at a time.

#include "kernel.hpp"
#include "quadmc/config/params.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::model::lanes {

// The baseline build's functions at width 1.
const Kernel& scalar_kernel();

// One Dormand-Prince step of io (width 1) over [io.t, io.t + io.h] with `integrator`'s
// tolerances, the kernel's right-hand side at every stage (the gust speed of `wind` at the
// stage's time), then projected and reported (Kernel::finish). Throws what dopri5_integrate
// throws.
void dopri5_step(const Kernel& kernel, const Consts& k, const MeanWind& wind,
                 const Integrator& integrator, const StepIO& io);

}  // namespace quadmc::model::lanes
