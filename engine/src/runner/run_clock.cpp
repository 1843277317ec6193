#include "run_clock.hpp"

#include <algorithm>

namespace quadmc::runner {

bool should_stop(void* ctx) {
  const auto* c = static_cast<const StopContext*>(ctx);
  if (c->interrupt && c->interrupt->load(std::memory_order_relaxed)) return true;
  return std::chrono::steady_clock::now() > c->deadline;
}

std::chrono::steady_clock::time_point wall_deadline(std::chrono::steady_clock::time_point start,
                                                    double limit_s) {
  using clock = std::chrono::steady_clock;
  // Compared in seconds (doubles) first: a limit past what the clock's integer ticks can hold
  // (about 292 years of nanoseconds) would overflow the cast; it is "no limit".
  const double room = std::chrono::duration<double>(clock::time_point::max() - start).count() * 0.5;
  if (!(limit_s < room)) return clock::time_point::max();
  return start + std::chrono::duration_cast<clock::duration>(
                     std::chrono::duration<double>(std::max(0.0, limit_s)));
}

}  // namespace quadmc::runner
