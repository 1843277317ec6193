#include "quadmc/runner/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>

namespace quadmc::runner {

ProgressMode parse_progress_mode(const std::string& s) {
  if (s == "auto") return ProgressMode::automatic;
  if (s == "bar") return ProgressMode::bar;
  if (s == "lines") return ProgressMode::lines;
  if (s == "none") return ProgressMode::none;
  throw std::invalid_argument("progress mode '" + s + "' is not auto, bar, lines or none");
}

Progress::Progress(ProgressMode mode, std::uint64_t total, std::ostream& out)
    : mode_(mode), total_(total), out_(out) {
  if (mode_ == ProgressMode::automatic)
    mode_ = (&out == &std::cerr && isatty(STDERR_FILENO)) ? ProgressMode::bar : ProgressMode::lines;
  start_ = last_ = std::chrono::steady_clock::now();
}

std::string Progress::format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const auto t = static_cast<long long>(std::llround(s));
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lld:%02lld", t / 60, t % 60);
  return buf;
}

void Progress::update(std::uint64_t done, std::uint64_t failed) {
  if (listener_) listener_(done, failed, total_);
  if (mode_ == ProgressMode::none) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (mode_ == ProgressMode::bar ? 0.2 : 5.0)) return;
  last_ = now;
  draw(done, failed, false);
}

void Progress::draw(std::uint64_t done, std::uint64_t failed, bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : NAN;
  char buf[256];
  if (mode_ == ProgressMode::bar) {
    constexpr int kWidth = 30;
    const int filled = total_ ? static_cast<int>(kWidth * done / total_) : kWidth;
    std::string bar(filled, '#');
    bar.resize(kWidth, '.');
    std::snprintf(buf, sizeof buf, "\r[%s] %llu/%llu runs  %.1f runs/s  ETA %s  failed %llu ",
                  bar.c_str(), static_cast<unsigned long long>(done),
                  static_cast<unsigned long long>(total_), rate, format_duration(eta).c_str(),
                  static_cast<unsigned long long>(failed));
    out_ << buf << (final ? "\n" : "") << std::flush;
  } else {
    std::snprintf(buf, sizeof buf, "progress: %llu/%llu runs, %.1f runs/s, ETA %s, failed %llu",
                  static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_),
                  rate, format_duration(eta).c_str(), static_cast<unsigned long long>(failed));
    out_ << buf << "\n" << std::flush;
  }
}

void Progress::finish(std::uint64_t done, std::uint64_t failed) {
  if (listener_) listener_(done, failed, total_);
  if (mode_ == ProgressMode::none) return;
  if (mode_ == ProgressMode::bar) draw(done, failed, true);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  char buf[256];
  std::snprintf(buf, sizeof buf, "done: %llu of %llu runs in %s (%.1f runs/s), %llu failed",
                static_cast<unsigned long long>(done), static_cast<unsigned long long>(total_),
                format_duration(elapsed).c_str(), elapsed > 0 ? done / elapsed : 0.0,
                static_cast<unsigned long long>(failed));
  out_ << buf << "\n" << std::flush;
}

}  // namespace quadmc::runner
