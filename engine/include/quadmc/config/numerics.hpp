#pragma once
// The numerics version: which arithmetic produced a run's numbers. Reruns are bit-exact only
// between files written by the same numerics version (schemas/results.md, "Numerics policy").
// Bump it in the same change as anything that alters a computed value in the last bit (model,
// controller, integrator, random mapping, metric arithmetic), and regenerate the golden
// references and documented figures with it.

namespace quadmc {

// What each version changed (CHANGELOG.md: what moved, and which older files rerun how):
// 1: the raw-difference PDD2 controller, glibc's transcendental functions.
// 2: the filtered-derivative PDD2 by default (controller.derivative, docs/controller.md);
//    "raw" flights are unchanged bit for bit; new metrics command_chatter and
//    saturated_update_fraction.
// 3: metric windows (FlightConfig::metrics, docs/metrics.md "Windows"): rms_velocity_error
//    from 2 s after maneuver_start, the hover metrics from 3 s (after take-off), new metric
//    rms_position_error_hover; flights unchanged bit for bit, and every other metric too
//    (window_start 0). A stored study without metric windows reruns with all windows 0, the
//    version-2 definitions.
// 4: x^p of the wind profile (eq 19) and of the Dryden scales is model::pow
//    (quadmc/model/pow.hpp: table-driven exp(p log x), within 1.1 ulp of the correctly rounded
//    value, the same bits in every lane of every vector width) instead of glibc's pow (within
//    0.52 ulp); every flight with wind or turbulence moves in the last bits.
// 5: the Euler angles (euler_from_rotation: the controller's measurement, the observers'
//    sample, the recorded trajectory) use model::atan2 (quadmc/model/atan2.hpp: table-driven,
//    within 0.55 ulp of the correctly rounded atan2, the pitch's asin as an atan2 within
//    1.3 ulp) instead of glibc's atan2 and asin, so the lockstep kernel computes them at its
//    width with the same bits; and the model's divisions by a configuration constant (mass,
//    inertias, the motor's resistance, torque constant and speed-loop denominator), by |q| and
//    by |v_w| are products with the reciprocal, and so are the Dryden series' divisions by
//    small integers (1/n from a table, dryden_series.hpp). Every flight moves in the last bits.
// 6: the Dryden filter's exp and expm1 (turbulence::step, and the closed form of its noise
//    moments) are model::exp and model::expm1 (quadmc/model/exp.hpp: exp from model::pow's
//    table-driven e^y, within 1.05 ulp; expm1 by its series to x^19 / 19! for |x| <= 1, within
//    2.1 ulp) instead of glibc's, so the lockstep kernel computes them at its width. Flights
//    with turbulence move in the last bits; flights without it are unchanged bit for bit.
inline constexpr int kNumericsVersion = 6;

}  // namespace quadmc
