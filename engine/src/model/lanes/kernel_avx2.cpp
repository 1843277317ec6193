// The lockstep kernel built for avx2 (flags: engine/CMakeLists.txt); see kernel.inl.
#define QUADMC_ISA avx2
#include "kernel.inl"
