#include "coordinator.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "quadmc/mpi/wire.hpp"
#include "quadmc/version.hpp"

namespace quadmc::mpi::detail {

Coordinator::Coordinator(int world_size, std::string study_sha256, std::filesystem::path partial,
                         const std::vector<std::uint64_t>& kept)
    : world_size_(world_size),
      active_(world_size - 1),
      study_sha256_(std::move(study_sha256)),
      threads_(static_cast<std::size_t>(world_size), 1),
      partial_(std::move(partial)),
      kept_(kept) {
  std::sort(kept_.begin(), kept_.end());
}

std::vector<std::uint64_t> Coordinator::claim(int threads) {
  std::lock_guard lock(mutex_);
  if (stopping_ || (interrupt_ && interrupt_->load()) || next_ >= samples_.size()) return {};
  // Guided self-scheduling: blocks shrink as the study runs out, so ranks finish together even
  // when fewer samples than ranks remain; 16 samples per thread keep the tail of each block
  // (threads idle while the block's last samples fly) near 1/16 of it.
  const std::size_t remaining = samples_.size() - next_;
  const std::size_t guided = (remaining + 2 * world_size_ - 1) / (2 * world_size_);
  const std::size_t n = std::min<std::size_t>(16 * static_cast<std::size_t>(threads), guided);
  const auto block = samples_.subspan(next_, std::max<std::size_t>(1, n));
  next_ += block.size();
  return {block.begin(), block.end()};
}

void Coordinator::answer(int rank) {
  const auto block = claim(threads_[rank]);
  send_samples(rank, block);
  if (block.empty()) --active_;
}

void Coordinator::fail(const std::string& why) {
  std::lock_guard lock(mutex_);
  if (error_.empty()) error_ = why;
  stopping_ = true;
}

void Coordinator::handle(Message& m, std::vector<io::SampleRows>& got) {
  const std::string who = "rank " + std::to_string(m.source);
  if (m.tag == kHello) {
    std::istringstream is(
        std::string(reinterpret_cast<const char*>(m.bytes.data()), m.bytes.size()));
    int threads = 1;
    std::string sha, commit;
    is >> threads >> sha >> commit;
    threads_[m.source] = std::max(1, threads);
    if (sha != study_sha256_)
      fail(who + " read another study (study_sha256 " + sha + ", rank 0 " + study_sha256_ +
           "): every rank must see the same study file");
    else if (commit != kGitCommit)
      fail(who + " runs another build (" + commit + ", rank 0 " + kGitCommit +
           "): every rank must run the same quadmc");
  } else if (m.tag == kResults) {
    got = unpack(m.bytes);
    // A worker wrote its kept samples' trajectories itself: their done flags may only be set
    // once rank 0 sees the files (an output directory on a disk the ranks do not share would
    // otherwise lose them silently). A missing one is not written, so --resume flies it again.
    std::erase_if(got, [&](const io::SampleRows& r) {
      if (!r.trajectories.empty() || !std::binary_search(kept_.begin(), kept_.end(), r.sample))
        return false;
      const auto side = io::PartialFile::side_file(partial_, r.sample);
      if (std::filesystem::exists(side)) return false;
      fail(who + " wrote the trajectories of sample " + std::to_string(r.sample) + " to " +
           side.string() +
           ", which rank 0 does not see: -o must be on a filesystem every rank shares");
      return true;
    });
  } else if (m.tag == kError) {
    fail(who + ": " + std::string(reinterpret_cast<const char*>(m.bytes.data()), m.bytes.size()));
  } else {
    fail(who + " sent an unknown message (tag " + std::to_string(m.tag) + ")");
  }
  answer(m.source);
}

void Coordinator::release() {
  stopping_ = true;
  while (active_ > 0) {
    Message m;
    receive(m, true);
    send_samples(m.source, {});
    --active_;
  }
}

runner::BatchSummary Coordinator::run(std::span<const std::uint64_t> samples,
                                      const runner::SampleFunction& fly, const runner::Sink& sink,
                                      const runner::BatchOptions& options,
                                      runner::Progress* progress) {
  {
    std::lock_guard lock(mutex_);
    samples_ = samples;
    next_ = 0;
    interrupt_ = options.interrupt;
  }
  runner::BatchSummary summary;

  // Rank 0 flies blocks too, through the runner's own batch driver, on a thread of its own so
  // this one stays free to answer the workers and write.
  std::mutex local_mutex;
  std::vector<io::SampleRows> local_rows;
  std::atomic<bool> local_done{false};
  std::exception_ptr local_error;
  std::thread local([&] {
    try {
      const int threads = runner::resolve_threads(options.threads);
      runner::BatchOptions lo = options;
      lo.flush_samples = std::numeric_limits<std::size_t>::max();
      lo.flush_seconds = std::numeric_limits<double>::infinity();
      for (;;) {
        const auto block = claim(threads);
        if (block.empty()) break;
        std::vector<io::SampleRows> rows;
        const auto b = runner::run_batch(
            block, fly,
            [&](std::span<const io::SampleRows> done) {
              rows.insert(rows.end(), done.begin(), done.end());
            },
            lo, nullptr);
        {
          std::lock_guard lock(local_mutex);
          for (auto& r : rows) local_rows.push_back(std::move(r));
        }
        if (b.interrupted) break;
      }
    } catch (...) {
      local_error = std::current_exception();
      stopping_ = true;
    }
    local_done = true;
  });

  // Group commit: every message waiting is taken (and answered) before one write of all it
  // brought, so when the writer falls behind its batches grow instead of its backlog, and the
  // fixed cost of a write (HDF5 calls per dataset, an fsync) is paid once per batch, not once
  // per --flush-every samples (docs/cluster.md, the writer's ceiling).
  using Clock = std::chrono::steady_clock;
  std::vector<io::SampleRows> buffer;
  auto last_flush = Clock::now();
  bool unsynced = false;  // the sink took rows since its last empty (sync) call
  const auto flush_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(std::min(options.flush_seconds, 1e6)));
  auto flush = [&] {
    if (buffer.empty()) {
      if (unsynced) sink(buffer);  // an empty batch: what was written goes onto the disk
      unsynced = false;
    } else {
      sink(buffer);
      buffer.clear();
      unsynced = true;
    }
    last_flush = Clock::now();
  };
  auto take = [&](std::vector<io::SampleRows>& rows) {
    for (auto& r : rows) {
      ++summary.samples_done;
      for (const auto& run : r.runs) {
        ++summary.runs_done;
        if (run.status != 0) ++summary.runs_failed;
      }
      buffer.push_back(std::move(r));
    }
  };
  try {
    for (;;) {
      const bool local_finished = local_done.load();
      bool busy = false;
      Message m;
      // Bounded by time, so that a writer that cannot keep up still writes every flush period.
      while (active_ > 0 && receive(m, false)) {
        std::vector<io::SampleRows> got;
        handle(m, got);
        take(got);
        busy = true;
        if (Clock::now() - last_flush >= flush_period) break;
      }
      std::vector<io::SampleRows> mine;
      {
        std::lock_guard lock(local_mutex);
        mine.swap(local_rows);
      }
      busy = busy || !mine.empty();
      take(mine);
      if (buffer.size() >= options.flush_samples || Clock::now() - last_flush >= flush_period)
        flush();
      if (progress) progress->update(summary.runs_done, summary.runs_failed);
      if (local_finished && active_ == 0) break;  // nothing can arrive any more
      if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    flush();
  } catch (...) {
    stopping_ = true;
    local.join();
    release();
    throw;
  }
  local.join();
  if (local_error) std::rethrow_exception(local_error);
  if (!error_.empty()) throw std::runtime_error(error_);
  summary.interrupted = summary.samples_done < samples.size();
  if (progress) progress->finish(summary.runs_done, summary.runs_failed);
  return summary;
}

}  // namespace quadmc::mpi::detail
