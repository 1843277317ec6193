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

#include "quadmc/io/fault.hpp"

namespace quadmc::runner {
namespace {

// How often the writing thread wakes to redraw progress while no sample finishes.
constexpr std::chrono::milliseconds kProgressTick{200};

}  // namespace

int resolve_threads(int threads) {
  return threads > 0 ? threads : tbb::info::default_concurrency();
}

BatchSummary run_batch(std::span<const std::uint64_t> samples, const SampleFunction& fly,
                       const Sink& sink, const BatchOptions& options, Progress* progress) {
  using Clock = std::chrono::steady_clock;
  BatchSummary summary;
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
  auto notify = [&] {
    std::lock_guard lock(wake_mutex);
    wake.notify_one();
  };
  auto stop_requested = [&] {
    return failed_hard.load() || (options.interrupt && options.interrupt->load());
  };

  // Workers: a dedicated thread enters the arena, so the calling thread stays free to write.
  std::thread worker([&] {
    try {
      tbb::task_arena arena(resolve_threads(options.threads));
      arena.execute([&] {
        // Task i: samples [i g, (i + 1) g) of the list; g = 1 unless a group function is set,
        // and never so large that a thread would have no task.
        const std::size_t threads = static_cast<std::size_t>(resolve_threads(options.threads));
        const std::size_t share = (samples.size() + threads - 1) / threads;
        const std::size_t g =
            options.fly_group
                ? std::clamp<std::size_t>(options.group, 1, std::max<std::size_t>(share, 1))
                : 1;
        const std::size_t tasks = (samples.size() + g - 1) / g;
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, tasks, 1),
            [&](const tbb::blocked_range<std::size_t>& range) {
              for (std::size_t i = range.begin(); i != range.end(); ++i) {
                if (stop_requested()) {
                  any_interrupted = true;
                  return;
                }
                try {
                  const io::fault::Task task;  // fault injection: the start event (fault.hpp)
                  const auto take = [&](std::optional<io::SampleRows>& rows) {
                    if (rows) {
                      finished.push(std::move(*rows));
                      notify();
                      io::fault::sample_finished();  // fault injection: the sample event
                    } else {
                      any_interrupted = true;
                    }
                  };
                  if (g == 1) {
                    auto rows = fly(samples[i]);
                    take(rows);
                  } else {
                    const std::size_t first = i * g;
                    auto rows = options.fly_group(
                        samples.subspan(first, std::min(g, samples.size() - first)));
                    for (auto& r : rows) take(r);
                  }
                } catch (...) {
                  std::lock_guard lock(error_mutex);
                  if (!error) error = std::current_exception();
                  failed_hard = true;
                }
              }
            },
            tbb::simple_partitioner());
      });
    } catch (...) {
      std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
    }
    workers_done = true;
    notify();
  });

  std::vector<io::SampleRows> buffer;
  auto last_flush = Clock::now();
  bool unsynced = false;  // the sink took rows since its last empty (sync) call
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
  // The longest the writing thread sleeps: the next time-based flush, and a progress refresh.
  const auto flush_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(std::min(options.flush_seconds, 1e6)));
  try {
    for (;;) {
      const bool done_before_drain = workers_done.load();
      io::SampleRows rows;
      while (finished.try_pop(rows)) {
        ++summary.samples_done;
        for (const auto& r : rows.runs) {
          ++summary.runs_done;
          if (r.status != 0) ++summary.runs_failed;
        }
        buffer.push_back(std::move(rows));
        if (buffer.size() >= options.flush_samples) flush();
      }
      if (Clock::now() - last_flush >= flush_period) flush();
      if (progress) progress->update(summary.runs_done, summary.runs_failed);
      if (done_before_drain) break;  // nothing can arrive after the workers finished
      std::unique_lock lock(wake_mutex);
      wake.wait_until(lock, std::min(last_flush + flush_period, Clock::now() + kProgressTick),
                      [&] { return !finished.empty() || workers_done.load(); });
    }
    flush();
  } catch (...) {
    failed_hard = true;
    worker.join();
    throw;
  }
  worker.join();
  if (error) std::rethrow_exception(error);
  summary.interrupted = summary.samples_done < samples.size();
  if (progress) progress->finish(summary.runs_done, summary.runs_failed);
  return summary;
}

}  // namespace quadmc::runner
