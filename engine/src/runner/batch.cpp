#include "quadmc/runner/batch.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

namespace quadmc::runner {

int resolve_threads(int threads) {
  return threads > 0 ? threads : tbb::info::default_concurrency();
}

BatchSummary run_batch(std::span<const std::uint64_t> samples, const SampleFunction& fly,
                       const Sink& sink, const BatchOptions& options, Progress* progress) {
  BatchSummary summary;
  tbb::concurrent_queue<io::SampleRows> finished;
  std::atomic<bool> workers_done{false};
  std::atomic<bool> failed_hard{false};
  std::atomic<bool> any_interrupted{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto stop_requested = [&] {
    return failed_hard.load() || (options.interrupt && options.interrupt->load());
  };

  // Workers: a dedicated thread enters the arena, so the calling thread stays free to write.
  std::thread worker([&] {
    try {
      tbb::task_arena arena(resolve_threads(options.threads));
      arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, samples.size(), 1),
            [&](const tbb::blocked_range<std::size_t>& range) {
              for (std::size_t i = range.begin(); i != range.end(); ++i) {
                if (stop_requested()) {
                  any_interrupted = true;
                  return;
                }
                try {
                  auto rows = fly(samples[i]);
                  if (rows)
                    finished.push(std::move(*rows));
                  else
                    any_interrupted = true;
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
  });

  std::vector<io::SampleRows> buffer;
  auto last_flush = std::chrono::steady_clock::now();
  auto flush = [&] {
    if (buffer.empty()) return;
    sink(buffer);
    buffer.clear();
    last_flush = std::chrono::steady_clock::now();
  };
  try {
    for (;;) {
      const bool done_before_drain = workers_done.load();
      io::SampleRows rows;
      bool got = false;
      while (finished.try_pop(rows)) {
        got = true;
        ++summary.samples_done;
        for (const auto& r : rows.runs) {
          ++summary.runs_done;
          if (r.status != 0) ++summary.runs_failed;
        }
        buffer.push_back(std::move(rows));
        if (buffer.size() >= options.flush_samples) flush();
      }
      const double since =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last_flush).count();
      if (since >= options.flush_seconds) flush();
      if (progress) progress->update(summary.runs_done, summary.runs_failed);
      if (done_before_drain) break;  // nothing can arrive after the workers finished
      if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(20));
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
