// The lockstep kernel built for avx512 (flags: engine/CMakeLists.txt); see kernel.inl.
#define QUADMC_ISA avx512
#include "kernel.inl"
