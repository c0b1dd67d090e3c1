// The stroboscopic clip of a sweep point (`sweep --movies`): the point's
// thumbnail (top view | section, bands by initial radius) once per pan
// period at pan phase 0, from the start of the averaging (the frame that
// fixes the bands, as for the thumbnail) to the end of the run, as a short
// small H.264 MP4 browsers play (io::VideoEncoder: yuv420p, faststart).
#pragma once

#include <memory>
#include <string>

#include "panflow/io/scene.hpp"
#include "sinks.hpp"

namespace panflow::app {

inline constexpr int kClipMaxFrames = 120;  // longer runs take every k-th period
inline constexpr double kClipFps = 12;

// Frames at drive_start + m T (T the pan period) for the m from the end of
// the transient up to t_end; nullptr if the pan does not move (no period).
// The clip is written to `path` by commit() (nothing if the run fails).
std::unique_ptr<FrameSink> makeStrobeClipSink(const io::Scene& scene, const sim::SimConfig& config,
                                              const std::string& path, double transient,
                                              double t_end);

}  // namespace panflow::app
