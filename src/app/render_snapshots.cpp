#include "render_snapshots.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "counted.hpp"
#include "interrupt.hpp"
#include "movie.hpp"
#include "panflow/core/error.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/provenance.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/io/snapshot.hpp"
#include "progress.hpp"
#include "saved_frames.hpp"
#include "simulate.hpp"

namespace panflow::app {

int renderSnapshots(const RenderOptions& options) {
  namespace fs = std::filesystem;
  io::SnapshotReader reader(options.snapshots);
  if (reader.frameCount() == 0)
    throw InputError("snapshot file " + options.snapshots + ": no frames to render");
  // The resolved scene travels inside the snapshot file, so re-rendering
  // needs nothing else; --scene replaces it (its physics must match).
  io::Scene scene =
      options.scene.empty()
          ? io::parseEmbeddedScene(reader.header().scene_text,
                                   options.snapshots + " (embedded scene)", options.sets)
          : io::loadScene(options.scene, options.sets);
  // render has nothing else to make: refuse before the GL context and the output folder.
  if (!scene.render.movie && !scene.render.poster)
    throw InputError(
        "panflow render makes movie.mp4 and poster.png, and the scene turns both off "
        "(render.movie = false, render.poster = false): set render.movie = true or "
        "render.poster = true (e.g. --set render.movie=true)");
  io::checkSnapshotMatchesScene(reader.header(), options.snapshots, scene.sim, scene.source);
  io::setSceneHash(io::sceneHash(io::resolvedSceneToml(scene)));  // the movie and poster carry it
  const sim::Frame first = reader.read(0);
  const std::size_t count = reader.frameCount();
  const double t0 = first.time;
  const double t_end = count > 1 ? reader.read(count - 1).time : t0;
  const double spacing = count > 1 ? (t_end - t0) / static_cast<double>(count - 1) : 0;
  sim::SimConfig config = scene.sim;
  config.pan.drive_start = first.time - first.drive_time;

  const fs::path out = options.out_dir.empty() ? fs::path(options.snapshots).parent_path()
                                               : fs::path(options.out_dir);
  io::claimOutputFolder(out.empty() ? "." : out.string(), {"movie.mp4", "poster.png"});
  std::unique_ptr<MovieOutput> movie = makeMovieSink(scene, config, out.string(), t0, t_end);
  const long frames = movie->frameCount();
  Progress progress(scene.name + " render", double(frames), options.progress,
                    Progress::Unit::FramesRead);
  long read = 0;
  long repeated = 0;
  long previous = -1;
  double worst_offset = 0;  // stored frame time - requested time
  long drawn = 0;
  for (;;) {
    if (stopRequested()) {
      std::fprintf(stderr, "panflow render: interrupted; no movie written\n");
      return 130;  // the movie's temp files go with the sink
    }
    const double t = movie->nextTime();
    if (!std::isfinite(t)) break;
    ++drawn;
    // Nearest stored frame (frames are evenly spaced in a snapshot file).
    const long index = spacing > 0 ? std::lround((t - t0) / spacing) : 0;
    const long clamped = std::clamp(index, 0L, static_cast<long>(count) - 1);
    const bool again = clamped == previous;
    repeated += again;
    previous = clamped;
    const sim::Frame frame = reader.read(static_cast<std::size_t>(clamped));
    if (!again)
      checkFrameFitsScene(
          frame, scene,
          "snapshot file " + options.snapshots + ", frame " + std::to_string(clamped));
    worst_offset = std::max(worst_offset, std::abs(frame.time - t));
    movie->consume(frame);
    progress.update(double(++read), 0, movie->backlog());
  }
  if (drawn == 0)
    throw InputError("snapshot file " + options.snapshots +
                     ": the movie settings select no frame of it "
                     "(render.start and render.length against the stored times " +
                     std::to_string(t0) + " to " + std::to_string(t_end) + " s)");
  while (!movie->waitDone(0.2)) {
    if (stopRequested()) {
      std::fprintf(stderr, "panflow render: interrupted; no movie written\n");
      return 130;
    }
    progress.update(double(read), 0, movie->backlog());
  }
  progress.update(double(read), 0, movie->backlog());
  movie->commit();
  progress.finish();
  if (repeated > 0)
    std::fprintf(stderr,
                 "panflow render: %s a stored frame: the snapshots are %.4g s "
                 "apart, farther apart than the movie's frame spacing (write snapshots more often, "
                 "or use render.time_mapping = \"time-lapse\" or \"stroboscopic\")\n",
                 (counted(static_cast<std::size_t>(repeated), "movie frame") +
                  (repeated == 1 ? " repeats" : " repeat"))
                     .c_str(),
                 spacing);
  if (worst_offset > 1e-9)
    std::fprintf(stderr,
                 "panflow render: movie frames use the nearest stored frame, up to %.3g s from the "
                 "requested instant\n",
                 worst_offset);
  std::fprintf(stderr, "panflow render: outputs in %s\n", out.string().c_str());
  return 0;
}

}  // namespace panflow::app
