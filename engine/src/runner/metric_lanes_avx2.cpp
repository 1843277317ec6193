// The metrics' lanes built for avx2 (flags: engine/CMakeLists.txt); see metric_lanes.inl.
#define QUADMC_LANES_ISA avx2
#include "metric_lanes.inl"
