#include "protocol.hpp"

#include <mpi.h>

#include <climits>
#include <stdexcept>

namespace quadmc::mpi::detail {
namespace {

int checked_count(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(INT_MAX))
    throw std::runtime_error("mpi: a message of " + std::to_string(bytes) +
                             " bytes is above MPI's int count (fewer kept trajectories per block)");
  return static_cast<int>(bytes);
}

}  // namespace

void send(int dest, int tag, std::span<const std::byte> bytes) {
  MPI_Send(bytes.data(), checked_count(bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}

void send_text(int dest, int tag, const std::string& text) {
  send(dest, tag, std::as_bytes(std::span(text.data(), text.size())));
}

void send_samples(int dest, std::span<const std::uint64_t> samples) {
  send(dest, kWork, std::as_bytes(samples));
}

bool receive(Message& m, bool wait) {
  MPI_Status st;
  if (wait) {
    MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
  } else {
    int flag = 0;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return false;
  }
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.bytes.resize(static_cast<std::size_t>(n));
  MPI_Recv(m.bytes.data(), n, MPI_BYTE, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return true;
}

std::vector<std::uint64_t> receive_samples() {
  MPI_Status st;
  MPI_Probe(0, kWork, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  if (n % static_cast<int>(sizeof(std::uint64_t)) != 0)
    throw std::runtime_error("mpi: malformed work message");
  std::vector<std::uint64_t> samples(static_cast<std::size_t>(n) / sizeof(std::uint64_t));
  MPI_Recv(samples.data(), n, MPI_BYTE, 0, kWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return samples;
}

}  // namespace quadmc::mpi::detail
