// Which simulated instants become video frames (the pan moves faster than any
// frame rate): real time, slow motion, time-lapse, or stroboscopic (one frame
// per pan period at a fixed phase, so the slow circulation shows without the
// vibration).
#pragma once

#include <cmath>
#include <limits>

#include "panflow/render/config.hpp"

namespace panflow::render {

class TimeMap {
 public:
  // Frames cover lab times [start, end]; the drive started at drive_start
  // with pan period `period` (infinite for a static pan).
  TimeMap(const RenderConfig& c, double start, double end, double drive_start, double period)
      : mode_(c.time_mapping),
        start_(start),
        end_(end),
        drive_start_(drive_start),
        period_(period) {
    switch (mode_) {
      case TimeMapping::RealTime:
        step_ = 1 / c.fps;
        break;
      case TimeMapping::SlowMotion:
        step_ = 1 / (c.fps * c.slow_motion);
        break;
      case TimeMapping::TimeLapse:
        step_ = c.time_lapse / c.fps;
        break;
      case TimeMapping::Stroboscopic: {
        step_ = period;
        const double phase = std::fmod(c.strobe_phase_deg / 360.0, 1.0);
        offset_ = drive_start + (phase < 0 ? phase + 1 : phase) * period;
        break;
      }
    }
    if (mode_ == TimeMapping::Stroboscopic) {
      // Only instants of the running drive have a pan phase.
      first_ =
          std::isfinite(period) ? std::max(0.0, std::ceil((start - offset_) / period - 1e-9)) : 0;
    }
  }
  // Lab time of video frame k, or +infinity past the end.
  double time(long k) const {
    const double t = mode_ == TimeMapping::Stroboscopic
                         ? (std::isfinite(period_) ? offset_ + (first_ + k) * period_
                                                   : std::numeric_limits<double>::infinity())
                         : start_ + k * step_;
    return t <= end_ + 1e-9 * std::max(1.0, std::abs(end_))
               ? t
               : std::numeric_limits<double>::infinity();
  }

 private:
  TimeMapping mode_;
  double start_, end_, drive_start_, period_;
  double step_ = 0, offset_ = 0, first_ = 0;
};

}  // namespace panflow::render
