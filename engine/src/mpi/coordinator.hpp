#pragma once
// Rank 0's side of the MPI run: runner::BatchFunction that deals blocks of samples to the worker
// ranks on demand, flies blocks on rank 0 as well, and feeds every finished sample to the
// runner's sink (the partial file) on the calling thread.

#include <atomic>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "protocol.hpp"
#include "quadmc/runner/batch.hpp"

namespace quadmc::mpi::detail {

class Coordinator {
 public:
  // `partial`: where workers put kept trajectories (side files); `kept`: the samples with them.
  Coordinator(int world_size, std::string study_sha256, std::filesystem::path partial,
              const std::vector<std::uint64_t>& kept);

  runner::BatchSummary run(std::span<const std::uint64_t> samples,
                           const runner::SampleFunction& fly, const runner::Sink& sink,
                           const runner::BatchOptions& options, runner::Progress* progress);
  // Stops every worker still waiting (when the runner returned or threw before run(), or run()
  // threw): answers their messages with a stop, discarding any samples they bring.
  void release();

 private:
  // The next block for a rank with `threads` threads; empty when none is left or stopping.
  std::vector<std::uint64_t> claim(int threads);
  void answer(int rank);  // sends claim(...) to a worker; an empty one stops it
  void handle(Message& m, std::vector<io::SampleRows>& got);
  void fail(const std::string& why);
  // Rank 0's own share: blocks claimed and flown on a thread of their own until none is left,
  // their rows left in `own` for the writing thread.
  struct OwnBlocks {
    std::mutex mutex;
    std::vector<io::SampleRows> rows;  // flown, not yet taken by the writer
    std::atomic<bool> done{false};
    std::exception_ptr error;
  };
  void fly_own(const runner::SampleFunction& fly, const runner::BatchOptions& options,
               OwnBlocks& own);

  int world_size_;
  int active_;  // workers not yet sent a stop
  std::string study_sha256_;
  std::vector<int> threads_;
  std::filesystem::path partial_;
  std::vector<std::uint64_t> kept_;  // sorted

  std::mutex mutex_;  // the dealer: rank 0's own flying thread claims blocks too
  std::span<const std::uint64_t> samples_;
  std::size_t next_ = 0;
  std::atomic<bool> stopping_{false};
  const std::atomic<bool>* interrupt_ = nullptr;
  std::string error_;  // the first worker error
};

}  // namespace quadmc::mpi::detail
