// A progress line on stderr: simulated time, events/s and ETA. Redrawn in
// place on a terminal, a plain line every 10% otherwise (CI logs).
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace panflow::app {

class Progress {
 public:
  Progress(std::string label, double total, bool enabled)
      : label_(std::move(label)), total_(total), enabled_(enabled), tty_(isatty(2)),
        start_(Clock::now()), last_draw_(start_) {}

  void update(double done, unsigned long long events) {
    if (!enabled_) return;
    const auto now = Clock::now();
    const double fraction = total_ > 0 ? done / total_ : 1;
    if (tty_) {
      if (now - last_draw_ < std::chrono::milliseconds(200) && fraction < 1) return;
    } else {
      if (fraction < next_report_) return;
      next_report_ += 0.1;
    }
    last_draw_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double rate = wall > 0 ? events / wall : 0;
    const double eta = fraction > 0 ? wall * (1 - fraction) / fraction : 0;
    const int width = 24;
    const int filled = static_cast<int>(fraction * width + 0.5);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "%s%s [%s] %5.1f%%  t = %.3f / %.3f s  %.2f M events/s  ETA %s%s",
                 tty_ ? "\r" : "", label_.c_str(), bar.c_str(), 100 * fraction, done, total_,
                 rate / 1e6, clock(eta).c_str(), tty_ ? "  " : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_ && tty_) std::fputc('\n', stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  static std::string clock(double seconds) {
    const long s = static_cast<long>(seconds + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    return buf;
  }
  std::string label_;
  double total_;
  bool enabled_, tty_;
  Clock::time_point start_, last_draw_;
  double next_report_ = 0.1;
};

}  // namespace panflow::app
