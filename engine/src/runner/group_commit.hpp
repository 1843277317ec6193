#pragma once
// The one writer's group commit, shared by the batch driver (batch.cpp) and the MPI coordinator
// (mpi/coordinator.cpp): finished samples are counted and buffered on the writing thread, and
// handed to the sink in groups -- when the caller sees `flush_samples` waiting (full) or
// `flush_seconds` passed since the last write (due). A flush with nothing waiting after a write
// hands the sink an empty batch: its signal to put what it wrote onto the disk (the done flags
// of io::PartialFile::write). Only the grouping depends on timing, never the rows written.

#include <chrono>
#include <cstddef>
#include <vector>

#include "quadmc/io/results.hpp"
#include "quadmc/runner/batch.hpp"
#include "quadmc/runner/progress.hpp"

namespace quadmc::runner {

class GroupCommit {
 public:
  using Clock = std::chrono::steady_clock;

  // The sink and the progress display (null: none) must outlive the writer.
  GroupCommit(const Sink& sink, const BatchOptions& options, Progress* progress);

  // Counts a finished sample (its runs, and those that failed) and buffers its rows.
  void take(io::SampleRows&& rows);
  void take(std::vector<io::SampleRows>& rows);  // each of them, in order; `rows` is left empty
  bool full() const { return buffer_.size() >= flush_samples_; }
  bool due() const { return Clock::now() - last_flush_ >= flush_period_; }
  Clock::time_point next_due() const { return last_flush_ + flush_period_; }
  // Writes what waits; with nothing waiting, syncs what the sink took since its last sync.
  void flush();
  void show_progress() const;
  // The summary of a finished loop over `samples` (interrupted: some were not written), shown
  // as the progress display's last line.
  BatchSummary finish(std::size_t samples);

 private:
  const Sink& sink_;
  std::size_t flush_samples_;
  Clock::duration flush_period_;
  Progress* progress_;
  std::vector<io::SampleRows> buffer_;
  Clock::time_point last_flush_;
  bool unsynced_ = false;  // the sink took rows since its last empty (sync) call
  BatchSummary summary_;
};

}  // namespace quadmc::runner
