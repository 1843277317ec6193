#include "group_commit.hpp"

#include <algorithm>

namespace quadmc::runner {

GroupCommit::GroupCommit(const Sink& sink, const BatchOptions& options, Progress* progress)
    : sink_(sink),
      flush_samples_(options.flush_samples),
      // Capped: an infinite period (the workers' and rank 0's own blocks) would overflow.
      flush_period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(std::min(options.flush_seconds, 1e6)))),
      progress_(progress),
      last_flush_(Clock::now()) {}

void GroupCommit::take(io::SampleRows&& rows) {
  ++summary_.samples_done;
  for (const auto& run : rows.runs) {
    ++summary_.runs_done;
    if (run.status != 0) ++summary_.runs_failed;
  }
  buffer_.push_back(std::move(rows));
}

void GroupCommit::take(std::vector<io::SampleRows>& rows) {
  for (auto& r : rows) take(std::move(r));
  rows.clear();
}

void GroupCommit::flush() {
  if (buffer_.empty()) {
    if (unsynced_) sink_(buffer_);  // an empty batch: what was written goes onto the disk
    unsynced_ = false;
  } else {
    sink_(buffer_);
    buffer_.clear();
    unsynced_ = true;
  }
  last_flush_ = Clock::now();
}

void GroupCommit::show_progress() const {
  if (progress_) progress_->update(summary_.runs_done, summary_.runs_failed);
}

BatchSummary GroupCommit::finish(std::size_t samples) {
  summary_.interrupted = summary_.samples_done < samples;
  if (progress_) progress_->finish(summary_.runs_done, summary_.runs_failed);
  return summary_;
}

}  // namespace quadmc::runner
