#pragma once
// A run's clock: when it started and ended (its wall_time_s), and when it must stop -- its
// wall-time limit passed or the run was interrupted -- read by the flight through
// flight::Limits::should_stop.

#include <atomic>
#include <chrono>

#include "quadmc/flight/flight.hpp"

namespace quadmc::runner {

// What should_stop reads: the wall-time deadline and the interrupt flag (null: none).
struct StopContext {
  std::chrono::steady_clock::time_point deadline;
  const std::atomic<bool>* interrupt;
};

// flight::Limits::should_stop for a StopContext: interrupted, or past the deadline.
bool should_stop(void* ctx);

// When a flight started at `start` with a wall-time limit of `limit_s` seconds must stop: the
// clock's maximum (no limit) when the limit does not fit in the clock's range.
std::chrono::steady_clock::time_point wall_deadline(std::chrono::steady_clock::time_point start,
                                                    double limit_s);

// Its wall-time deadline starts when the run does (on_start: its batch starts flying), and its
// span is kept for wall_time_s.
struct RunClock final : flight::Observer {
  RunClock(double limit_s, const std::atomic<bool>* interrupt) : limit(limit_s) {
    stop.interrupt = interrupt;
    stop.deadline = std::chrono::steady_clock::time_point::max();
    start = end = std::chrono::steady_clock::now();  // a run that never starts took no time
  }
  void on_start(const flight::StepSample&) override {
    start = std::chrono::steady_clock::now();
    stop.deadline = wall_deadline(start, limit);
  }
  void on_step(const flight::StepSample&) override {}
  void on_finish(const flight::Outcome&) override { end = std::chrono::steady_clock::now(); }
  bool reads_wind() const override { return false; }
  bool reads_steps() const override { return false; }
  double seconds() const { return std::chrono::duration<double>(end - start).count(); }

  double limit;  // s
  StopContext stop{};
  std::chrono::steady_clock::time_point start{}, end{};
};

}  // namespace quadmc::runner
