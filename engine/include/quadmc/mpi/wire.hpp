#pragma once
// The bytes a worker rank sends rank 0: finished samples (rows and kept trajectories), packed
// without conversion so every double arrives with the bits it was computed with. Both ends run
// the same build on the same architecture (rank 0 checks the commit), so native byte order.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "quadmc/io/results.hpp"

namespace quadmc::mpi {

std::vector<std::byte> pack(std::span<const io::SampleRows> samples);
// Throws std::runtime_error on a truncated or malformed buffer.
std::vector<io::SampleRows> unpack(std::span<const std::byte> bytes);

}  // namespace quadmc::mpi
