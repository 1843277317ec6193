#pragma once
// Progress of a batch: a live bar on a terminal (done/total, runs per second, ETA, failures), a
// plain line every few seconds otherwise, or silence; and the summary line at the end.

#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>

namespace quadmc::runner {

enum class ProgressMode { automatic, bar, lines, none };
ProgressMode parse_progress_mode(const std::string& s);  // auto|bar|lines|none

class Progress {
 public:
  // `total` runs in this batch, `out` usually std::cerr; `automatic` picks bar when `out` is
  // std::cerr and stderr is a terminal.
  Progress(ProgressMode mode, std::uint64_t total, std::ostream& out);
  // Told (done, failed, total) on every update and at finish, unthrottled, on the thread that
  // updates (run_batch's writing thread): the Python module's progress callback and Ctrl-C check.
  using Listener = std::function<void(std::uint64_t, std::uint64_t, std::uint64_t)>;
  void listen(Listener listener) { listener_ = std::move(listener); }
  void update(std::uint64_t done, std::uint64_t failed);  // rate-limited drawing
  void finish(std::uint64_t done, std::uint64_t failed);  // final state + summary line

  static std::string format_duration(double seconds);  // "1:02:03", "4:05"

 private:
  void draw(std::uint64_t done, std::uint64_t failed, bool final);
  ProgressMode mode_;
  std::uint64_t total_;
  std::ostream& out_;
  std::chrono::steady_clock::time_point start_, last_;
  Listener listener_;
};

}  // namespace quadmc::runner
