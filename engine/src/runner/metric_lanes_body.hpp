#pragma once
// The metrics' lanes between the caller (metric_lanes.cpp: the counting, the reference rows and
// the choice of instruction set) and the vector arithmetic (metric_lanes.inl, one unit per
// instruction set). Internal to the runner.

#include <cstddef>

#include "quadmc/runner/metric_lanes.hpp"

namespace quadmc::runner::metric_lanes {

// What the caller worked out for one step lane by lane: each lane's reference row of the step
// (null: none), whether it has one (1 or 0), whether it lacks one it should have (NaN
// differences), whether any lane has one and whether all that have one have the same, and
// whether the sample begins a control period.
template <int B>
struct Step {
  const double* row[B] = {};
  double matched[B] = {};
  double missing[B] = {};
  bool any = false;
  const double* shared = nullptr;  // the row of every lane that has one, if they all have the same
  bool period_start[B] = {};
};

#define QL_DECLARE(isa, B)                                                           \
  namespace isa {                                                                    \
  void start(State<B>& st, const Setup<B>& c, const Signals& s, const Step<B>& k);   \
  void advance(State<B>& st, const Setup<B>& c, const Signals& s, const Step<B>& k); \
  }
QL_DECLARE(sse2, 1)
QL_DECLARE(sse2, 2)
QL_DECLARE(sse2, 4)
QL_DECLARE(sse2, 8)
QL_DECLARE(avx2, 1)
QL_DECLARE(avx2, 2)
QL_DECLARE(avx2, 4)
QL_DECLARE(avx2, 8)
QL_DECLARE(avx512, 1)
QL_DECLARE(avx512, 2)
QL_DECLARE(avx512, 4)
QL_DECLARE(avx512, 8)
#undef QL_DECLARE

}  // namespace quadmc::runner::metric_lanes
