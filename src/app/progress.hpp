// A progress line on stderr: the lab time simulated in this run ("t_lab",
// the settle included; the movie's text shows drive time), events/s, the
// movie's frames and the ETA. Redrawn in place on a terminal, a plain line every 10%
// otherwise (CI logs).
//
// The movie is drawn and encoded behind the engine (movie.hpp), so the run
// ends when the later of the two does: the ETA is the larger of the engine's
// (its elapsed time scaled by the simulated time still to go) and the
// movie's (frames still to draw times the seconds per frame of the slower
// stage), and the bar shows elapsed / (elapsed + ETA).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "sinks.hpp"

namespace panflow::app {

class Progress {
 public:
  // Simulated seconds (`simulate`, `run`) or frames read (`render`).
  enum class Unit { Seconds, FramesRead };

  Progress(std::string label, double total, bool enabled, Unit unit = Unit::Seconds)
      : label_(std::move(label)),
        total_(total),
        enabled_(enabled),
        unit_(unit),
        tty_(isatty(2)),
        start_(Clock::now()),
        last_draw_(start_) {}

  // done: simulated seconds (or frames read) so far of total; movie: the
  // movie's frames.
  void update(double done, unsigned long long events, const FrameSink::Backlog& movie = {}) {
    if (!enabled_) return;
    const auto now = Clock::now();
    const double wall = std::chrono::duration<double>(now - start_).count();
    if (!method_done_) method_wall_ = wall;
    const double engine_fraction = total_ > 0 ? std::min(1.0, done / total_) : 1;
    const double engine_eta =
        engine_fraction > 0 ? wall * (1 - engine_fraction) / engine_fraction : 0;
    const double movie_eta =
        movie.total > 0 ? double(movie.total - movie.done) * movie.seconds_per_item : 0;
    const double eta = std::max(engine_eta, movie_eta);
    const bool finished = engine_fraction >= 1 && movie.done >= movie.total;
    // Before the movie's cost is known, the share of its frames done.
    const bool movie_unknown = movie.total > 0 && !(movie.seconds_per_item > 0);
    const double fraction =
        finished         ? 1
        : movie_unknown  ? std::min(engine_fraction, double(movie.done) / double(movie.total))
        : wall + eta > 0 ? wall / (wall + eta)
                         : engine_fraction;
    if (tty_) {
      if (now - last_draw_ < std::chrono::milliseconds(200) && !finished) return;
    } else {
      if (fraction < next_report_ && !(finished && !reported_end_)) return;
      while (next_report_ <= fraction) next_report_ += 0.1;
      reported_end_ = finished;
    }
    last_draw_ = now;
    const double rate = method_wall_ > 0 ? events / method_wall_ : 0;
    const int width = 24;
    const int filled = static_cast<int>(fraction * width + 0.5);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::string frames;
    if (movie.total > 0) {
      char buf[96];
      if (movie.done > 0 && movie.seconds_per_item > 0)
        std::snprintf(buf, sizeof buf, "  %s %ld/%ld frames %.1f frames/s", movie.name, movie.done,
                      movie.total, 1 / movie.seconds_per_item);
      else
        std::snprintf(buf, sizeof buf, "  %s %ld/%ld frames", movie.name, movie.done, movie.total);
      frames = buf;
    }
    char work[96];
    if (unit_ == Unit::Seconds)
      std::snprintf(work, sizeof work, "t_lab = %.3f / %.3f s  %.2f M events/s", done, total_,
                    rate / 1e6);
    else
      std::snprintf(work, sizeof work, "read %.0f / %.0f frames", done, total_);
    std::fprintf(stderr, "%s%s [%s] %5.1f%%  %s%s  ETA %s%s", tty_ ? "\r" : "", label_.c_str(),
                 bar.c_str(), 100 * fraction, work, frames.c_str(), clock(eta).c_str(),
                 tty_ ? "  " : "\n");
    std::fflush(stderr);
  }
  // The engine (or DEM) has stopped; the movie may go on drawing. Its events
  // per second stay those of its own running time.
  void methodDone() { method_done_ = true; }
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
  bool enabled_;
  Unit unit_;
  bool tty_;
  Clock::time_point start_, last_draw_;
  double next_report_ = 0.1;
  bool reported_end_ = false;
  bool method_done_ = false;
  double method_wall_ = 0;  // wall time of the method's last update
};

}  // namespace panflow::app
