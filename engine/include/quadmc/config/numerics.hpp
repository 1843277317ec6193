#pragma once
// The numerics version: which arithmetic produced a run's numbers. Reruns are bit-exact only
// between files written by the same numerics version (schemas/results.md, "Numerics policy").
// Bump it in the same change as anything that alters a computed value in the last bit (model,
// controller, integrator, random mapping, metric arithmetic), and regenerate the golden
// references and documented figures with it.

namespace quadmc {

// 1: the engine of sessions 1-2 (raw-difference PDD2, scalar flight loop).
// 2: session 3: filtered-derivative PDD2 by default (controller.derivative, docs/controller.md);
//    "raw" flights are unchanged bit for bit; new metrics command_chatter and
//    saturated_update_fraction.
inline constexpr int kNumericsVersion = 2;

}  // namespace quadmc
