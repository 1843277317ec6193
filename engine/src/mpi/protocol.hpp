#pragma once
// The messages between rank 0 and the worker ranks (all on MPI_COMM_WORLD, plain bytes):
//   worker -> 0  kHello    "<threads> <study sha256> <git commit>"   once; asks for a block
//   worker -> 0  kResults  pack(finished samples)                    asks for the next block
//   worker -> 0  kError    what flying a block threw                 asks to be stopped
//   0 -> worker  kWork     the block's sample indices (uint64); none = stop, the last message
// Every worker message is answered by exactly one kWork. Only the main thread of a rank calls
// MPI (MPI_THREAD_FUNNELED).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace quadmc::mpi::detail {

enum Tag : int { kHello = 1, kResults = 2, kError = 3, kWork = 4 };

struct Message {
  int source = 0;
  int tag = 0;
  std::vector<std::byte> bytes;
};

void send(int dest, int tag, std::span<const std::byte> bytes);
void send_text(int dest, int tag, const std::string& text);
void send_samples(int dest, std::span<const std::uint64_t> samples);
// The next worker message: waits for one, or with `wait` false returns false when none is here.
bool receive(Message& m, bool wait);
std::vector<std::uint64_t> receive_samples();  // the next kWork from rank 0

}  // namespace quadmc::mpi::detail
