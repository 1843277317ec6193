#include "quadmc/runner/batch.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "group_commit.hpp"
#include "quadmc/io/fault.hpp"

namespace quadmc::runner {
int resolve_threads(int threads) {
  return threads > 0 ? threads : tbb::info::default_concurrency();
}

namespace {

// How often the writing thread wakes to redraw progress while no sample finishes.
constexpr std::chrono::milliseconds kProgressTick{200};

// What the flying threads share with the writing thread.
struct Shared {
  tbb::concurrent_queue<io::SampleRows> finished;
  std::atomic<bool> workers_done{false};
  std::atomic<bool> failed_hard{false};
  std::atomic<bool> any_interrupted{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  // Wakes the writing thread when a sample finishes or the workers end (no polling: a block's
  // last sample is written, and run_batch returns, as soon as it is flown).
  std::mutex wake_mutex;
  std::condition_variable wake;
  void notify() {
    std::lock_guard lock(wake_mutex);
    wake.notify_one();
  }
  bool stop_requested(const BatchOptions& options) const {
    return failed_hard.load() || (options.interrupt && options.interrupt->load());
  }
};

// The workers: every sample of the list flown on an arena of options.threads, each finished one
// queued for the writing thread.
void fly_all(std::span<const std::uint64_t> samples, const SampleFunction& fly,
             const BatchOptions& options, Shared& sh) {
  tbb::task_arena arena(resolve_threads(options.threads));
  arena.execute([&] {
    // Task i: samples [i g, (i + 1) g) of the list; g = 1 unless a group function is set,
    // and never so large that a thread would have no task.
    const std::size_t threads = static_cast<std::size_t>(resolve_threads(options.threads));
    const std::size_t share = (samples.size() + threads - 1) / threads;
    const std::size_t g = options.fly_group ? std::clamp<std::size_t>(
                                                  options.group, 1, std::max<std::size_t>(share, 1))
                                            : 1;
    const std::size_t tasks = (samples.size() + g - 1) / g;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, tasks, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) {
            if (sh.stop_requested(options)) {
              sh.any_interrupted = true;
              return;
            }
            try {
              const io::fault::Task task;  // fault injection: the start event (fault.hpp)
              const auto take = [&](std::optional<io::SampleRows>& rows) {
                if (rows) {
                  sh.finished.push(std::move(*rows));
                  sh.notify();
                  io::fault::sample_finished();  // fault injection: the sample event
                } else {
                  sh.any_interrupted = true;
                }
              };
              if (g == 1) {
                auto rows = fly(samples[i]);
                take(rows);
              } else {
                const std::size_t first = i * g;
                auto rows =
                    options.fly_group(samples.subspan(first, std::min(g, samples.size() - first)));
                for (auto& r : rows) take(r);
              }
            } catch (...) {
              std::lock_guard lock(sh.error_mutex);
              if (!sh.error) sh.error = std::current_exception();
              sh.failed_hard = true;
            }
          }
        },
        tbb::simple_partitioner());
  });
}

}  // namespace

BatchSummary run_batch(std::span<const std::uint64_t> samples, const SampleFunction& fly,
                       const Sink& sink, const BatchOptions& options, Progress* progress) {
  using Clock = GroupCommit::Clock;
  Shared sh;
  // Workers: a dedicated thread enters the arena, so the calling thread stays free to write.
  std::thread worker([&] {
    try {
      fly_all(samples, fly, options, sh);
    } catch (...) {
      std::lock_guard lock(sh.error_mutex);
      if (!sh.error) sh.error = std::current_exception();
    }
    sh.workers_done = true;
    sh.notify();
  });

  GroupCommit writer(sink, options, progress);
  try {
    for (;;) {
      const bool done_before_drain = sh.workers_done.load();
      io::SampleRows rows;
      while (sh.finished.try_pop(rows)) {
        writer.take(std::move(rows));
        if (writer.full()) writer.flush();
      }
      if (writer.due()) writer.flush();
      writer.show_progress();
      if (done_before_drain) break;  // nothing can arrive after the workers finished
      // The longest the writing thread sleeps: the next time-based flush, and a progress refresh.
      std::unique_lock lock(sh.wake_mutex);
      sh.wake.wait_until(lock, std::min(writer.next_due(), Clock::now() + kProgressTick),
                         [&] { return !sh.finished.empty() || sh.workers_done.load(); });
    }
    writer.flush();
  } catch (...) {
    sh.failed_hard = true;
    worker.join();
    throw;
  }
  worker.join();
  if (sh.error) std::rethrow_exception(sh.error);
  return writer.finish(samples.size());
}

}  // namespace quadmc::runner
