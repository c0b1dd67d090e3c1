// The movie of a run: frames at the times of the render time map, drawn by
// the renderer with text and colour bar, encoded to movie.mp4; the last one
// is also poster.png. Used by `panflow run` (frames from the engine) and
// `panflow render` (frames from a snapshot file).
#pragma once

#include <memory>
#include <string>

#include "panflow/io/scene.hpp"
#include "sinks.hpp"

namespace panflow::app {

// Frames span lab times [t0, t_end]; the movie window is render.start /
// render.length in drive time, clipped to it.
std::unique_ptr<FrameSink> makeMovieSink(const io::Scene& scene, const sim::SimConfig& config,
                                         const std::string& out_dir, double t0, double t_end);

}  // namespace panflow::app
