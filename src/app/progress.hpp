// A progress line on stderr: the lab time simulated in this run ("t_lab",
// the settle included; the movie's text shows drive time), events/s, the
// movie's frames and the ETA. Redrawn in place on a terminal; otherwise (batch
// and CI logs) a plain line every 10% or every minute, whichever comes first,
// and one at the end.
//
// The movie is drawn and encoded behind the engine (movie.hpp), so the run
// ends when the later of the two does: the ETA is the larger of the engine's
// (its elapsed time scaled by the simulated time still to go) and the
// movie's (frames still to draw times the seconds per frame of the slower
// stage), and the bar shows elapsed / (elapsed + ETA). Until the engine has
// done any work there is no rate: the bar shows the engine's share and the
// ETA is unknown.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "sinks.hpp"

namespace panflow::app {

struct ProgressEstimate {
  double fraction;  // of the whole run, [0, 1]
  double eta;       // wall seconds still to go; NaN while unknown
};

// wall: seconds so far; engine_fraction: the engine's share of its work done.
inline ProgressEstimate estimateProgress(double wall, double engine_fraction,
                                         const FrameSink::Backlog& movie) {
  if (engine_fraction >= 1 && movie.done >= movie.total) return {1, 0};
  if (!(engine_fraction > 0) || !(wall > 0))
    return {std::clamp(engine_fraction, 0.0, 1.0), std::numeric_limits<double>::quiet_NaN()};
  const double engine_eta = wall * (1 - engine_fraction) / engine_fraction;
  // Before the movie's cost is known, the share of its frames done.
  const bool movie_unknown = movie.total > 0 && !(movie.seconds_per_item > 0);
  const double movie_eta = movie.total > 0 && !movie_unknown
                               ? double(movie.total - movie.done) * movie.seconds_per_item
                               : 0;
  const double eta = std::max(engine_eta, movie_eta);
  if (movie_unknown)
    return {std::min(engine_fraction, double(movie.done) / double(movie.total)), eta};
  return {wall / (wall + eta), eta};
}

// When a log (stderr not a terminal) gets a progress line: each time the
// share done passes another tenth, after a minute without one, and once at
// the end.
class ProgressLogSchedule {
 public:
  static constexpr double kStep = 0.1;
  static constexpr double kMaxSilence = 60;  // [s]

  bool due(double fraction, double wall, bool finished) {
    if (finished) {
      if (ended_) return false;
      ended_ = true;
    } else if (fraction < next_fraction_ && wall - last_wall_ < kMaxSilence) {
      return false;
    }
    while (next_fraction_ <= fraction) next_fraction_ += kStep;
    last_wall_ = wall;
    return true;
  }

 private:
  double next_fraction_ = kStep;
  double last_wall_ = 0;
  bool ended_ = false;
};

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
    const bool finished = engine_fraction >= 1 && movie.done >= movie.total;
    const auto [fraction, eta] = estimateProgress(wall, engine_fraction, movie);
    if (tty_) {
      if (now - last_draw_ < std::chrono::milliseconds(200) && !finished) return;
    } else if (!log_schedule_.due(fraction, wall, finished)) {
      return;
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
    if (!std::isfinite(seconds)) return "--:--:--";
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
  ProgressLogSchedule log_schedule_;
  bool method_done_ = false;
  double method_wall_ = 0;  // wall time of the method's last update
};

}  // namespace panflow::app
