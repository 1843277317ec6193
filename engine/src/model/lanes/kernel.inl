// The flight model's right-hand side, its RK4 step and the Dryden filter, written once for B
// lanes (lane.inl: the lane type; rhs.inl: motors, rigid body, rotors, wind; step.inl: the
// integrator step, the projection and what the loop reads after it; dryden.inl: the filter) and
// included by one translation unit per instruction set (QUADMC_ISA = sse2, avx2, avx512; the
// flags are in engine/CMakeLists.txt). Width 1 of the baseline (sse2) build is the scalar path:
// model::derivative, model::step and the flight of one run use it.
//
// Every width computes the same bits by construction: a lane's value depends only on its own
// inputs, through the same IEEE operations in the same order whatever B and the instruction set
// (tests/engine/flight/lockstep/kernel_test.cpp checks every width against width 1). Where the
// code follows Eigen's association, it is so that rotation_of and the observers' Eigen products
// agree with the kernel's rotation bit for bit:
//   3x3 R * v: rows 0 and 1 ((a0 + a1) + a2), row 2 (a0 + (a1 + a2)) (the packet and the scalar
//   remainder); R^T * v, dot and norm of 3-vectors: (a0 + a1) + a2; the norm of the state's
//   quaternion segment [w, x, y, z]: (w^2 + y^2) + (x^2 + z^2); Quaterniond::normalized() over the
//   coefficients [x, y, z, w]: (x^2 + z^2) + (y^2 + w^2). Where the model divides by a
//   configuration constant, |q|, |v_w| or the step's quaternion norm, both paths multiply by the
//   reciprocal; the constants' reciprocals are worked out once (Consts).
// No FMA (-ffp-contract=off everywhere, and no -mfma), elementwise + - * / and sqrt are IEEE
// correctly rounded on every width. The transcendental functions here, the wind profile's and the
// Dryden scales' pow, the Euler angles' atan2 and the Dryden filter's exp and expm1, are
// model::pow, atan2, exp and expm1 (quadmc/model/pow.hpp, atan2.hpp, exp.hpp), the scalar path's
// own functions, whose lanes compute the same operations at every width; the closed forms of the
// filter's noise series (turbulence::moment_integrals, rare) are the scalar path's function, called
// lane by lane.
// Branches of the scalar code are bit-mask selects. Every configuration value is a lane of its own
// (Consts), so lanes of different samples share a batch.
//
// No inline symbol shared with other translation units is instantiated here: one built with
// AVX-512 could be picked by the linker for the baseline code. The lane type and every function
// live in the instruction set's own namespace, model::pow, atan2 and exp have internal linkage;
// besides them only GCC's vector extensions, the builtins sqrt and memcpy, and the out-of-line
// turbulence::moment_integrals are used (atan2.hpp and exp.hpp call glibc for special values).

#include "kernel.hpp"
#include "quadmc/model/atan2.hpp"
#include "quadmc/model/dryden_altitude.hpp"
#include "quadmc/model/dryden_series.hpp"
#include "quadmc/model/exp.hpp"
#include "quadmc/model/pow.hpp"

#ifndef QUADMC_ISA
#error "define QUADMC_ISA (sse2, avx2, avx512) before including kernel.inl"
#endif

namespace quadmc::model::lanes::QUADMC_ISA {
namespace {

#define QUADMC_LANE [[gnu::always_inline]] inline

// clang-format off
#include "lane.inl"
#include "rhs.inl"
#include "step.inl"
#include "dryden.inl"
// clang-format on

#undef QUADMC_CHUNKS
#undef QUADMC_LANE

template <int B>
Kernel kernel_of() {
  return {&step<B>, &finish<B>, &rhs<B>, &motors<B>, &profile<B>, &moments<B>, &turbulence<B>};
}

}  // namespace

Kernel kernel(int lanes) {
  switch (lanes) {
    case 1:
      return kernel_of<1>();
    case 2:
      return kernel_of<2>();
    case 4:
      return kernel_of<4>();
    case 8:
      return kernel_of<8>();
    default:
      return {};
  }
}

}  // namespace quadmc::model::lanes::QUADMC_ISA
