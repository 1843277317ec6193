// The metrics' lanes built for avx512 (flags: engine/CMakeLists.txt); see metric_lanes.inl.
#define QUADMC_LANES_ISA avx512
#include "metric_lanes.inl"
