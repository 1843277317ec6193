// The lockstep kernel built for sse2 (flags: engine/CMakeLists.txt); see kernel.inl.
#define QUADMC_ISA sse2
#include "kernel.inl"
