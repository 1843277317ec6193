#include "coordinator.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "../runner/group_commit.hpp"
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

void Coordinator::fly_own(const runner::SampleFunction& fly, const runner::BatchOptions& options,
                          OwnBlocks& own) {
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
        std::lock_guard lock(own.mutex);
        for (auto& r : rows) own.rows.push_back(std::move(r));
      }
      if (b.interrupted) break;
    }
  } catch (...) {
    own.error = std::current_exception();
    stopping_ = true;
  }
  own.done = true;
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
  // Rank 0 flies blocks too, through the runner's own batch driver, on a thread of its own so
  // this one stays free to answer the workers and write.
  OwnBlocks own;
  std::thread local([&] { fly_own(fly, options, own); });

  // Group commit: every message waiting is taken (and answered) before one write of all it
  // brought, so when the writer falls behind its batches grow instead of its backlog, and the
  // fixed cost of a write (HDF5 calls per dataset, an fsync) is paid once per batch, not once
  // per --flush-every samples (docs/cluster.md, the writer's ceiling).
  runner::GroupCommit writer(sink, options, progress);
  try {
    for (;;) {
      const bool local_finished = own.done.load();
      bool busy = false;
      Message m;
      // Bounded by time, so that a writer that cannot keep up still writes every flush period.
      while (active_ > 0 && receive(m, false)) {
        std::vector<io::SampleRows> got;
        handle(m, got);
        writer.take(got);
        busy = true;
        if (writer.due()) break;
      }
      std::vector<io::SampleRows> mine;
      {
        std::lock_guard lock(own.mutex);
        mine.swap(own.rows);
      }
      busy = busy || !mine.empty();
      writer.take(mine);
      if (writer.full() || writer.due()) writer.flush();
      writer.show_progress();
      if (local_finished && active_ == 0) break;  // nothing can arrive any more
      if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    writer.flush();
  } catch (...) {
    stopping_ = true;
    local.join();
    release();
    throw;
  }
  local.join();
  if (own.error) std::rethrow_exception(own.error);
  if (!error_.empty()) throw std::runtime_error(error_);
  return writer.finish(samples.size());
}

}  // namespace quadmc::mpi::detail
