// The metrics' lanes built for sse2 (flags: engine/CMakeLists.txt); see metric_lanes.inl.
#define QUADMC_LANES_ISA sse2
#include "metric_lanes.inl"
