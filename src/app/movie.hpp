// The movie of a run: frames at the times of the render time map, drawn by
// the renderer with text and colour bar, encoded to movie.mp4; the last one
// is also poster.png. Used by `panflow run` (frames from the engine) and
// `panflow render` (frames from a snapshot file).
//
// Pipelined (the default), the frames are drawn on a render thread and
// encoded on an encoder thread while the caller goes on (see
// panflow/core/pipeline.hpp); the frames, their order and the files are the
// same as drawing and encoding each frame in turn (Serial).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "panflow/io/scene.hpp"
#include "sinks.hpp"

namespace panflow::app {

enum class MovieThreading { Pipelined, Serial };

// Called with a frame's index (from 0) on the render thread before the frame
// is drawn, and on the encoder thread before it is encoded, in a pipelined
// movie; what it throws is that stage's failure. For tests, which make a
// stage fail this way; panflow itself passes none (the stages are then the
// plain ones).
struct MovieStageHooks {
  std::function<void(long frame)> before_draw, before_encode;
};

// The movie's sink. It takes every frame of the movie window (the overlays
// and colours carry state from frame to frame) but draws only what the
// outputs need: every frame with render.movie, else the poster's (the last).
class MovieOutput : public FrameSink {
 public:
  // The frames of the movie window, drawn or not.
  virtual long frameCount() const = 0;
};

// Frames span lab times [t0, t_end]; the movie window is render.start /
// render.length in drive time, clipped to it. `scene` must outlive the sink.
// A frame that cannot be drawn or encoded fails the run as an output that
// could not be written (panflow::Error), naming the frame.
std::unique_ptr<MovieOutput> makeMovieSink(const io::Scene& scene, const sim::SimConfig& config,
                                           const std::string& out_dir, double t0, double t_end,
                                           MovieThreading threading = MovieThreading::Pipelined,
                                           MovieStageHooks hooks = {});

}  // namespace panflow::app
