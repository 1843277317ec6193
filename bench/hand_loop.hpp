#pragma once
// The same equations as the engine's full model (MODEL.md sections 1-5: quaternion kinematics,
// gravity, thrust, drag, wind with the gust sequence, profile and effective area, centripetal and
// gyroscopic terms, rotor torques, BLDC motors with the speed loop), written by hand with plain
// arrays and fixed rotor commands -- no controller, observers, ground contact or abstraction.
// Its speed is the yardstick for the engine's overhead.

#include "quadmc/config/params.hpp"

namespace quadmc::bench {

// Integrates `steps` RK4 steps of size cfg.integrator.dt from hover; returns a checksum so the
// compiler cannot drop the work.
double hand_loop(const FlightConfig& cfg, long steps);

}  // namespace quadmc::bench
