#include "export_cmd.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "counted.hpp"
#include "panflow/core/error.hpp"
#include "panflow/io/atomic_file.hpp"

namespace panflow::app {

namespace {

// A frame counter on stderr: redrawn in place on a terminal, a line every
// 10% otherwise (CI logs).
class FrameProgress {
 public:
  FrameProgress(std::string label, std::size_t total, bool enabled)
      : label_(std::move(label)),
        total_(total),
        enabled_(enabled),
        tty_(isatty(2)),
        start_(Clock::now()) {}
  void update(std::size_t done) {
    if (!enabled_) return;
    const auto now = Clock::now();
    const double fraction = total_ > 0 ? double(done) / total_ : 1;
    if (tty_ ? (now - last_ < std::chrono::milliseconds(200) && done < total_) : fraction < next_)
      return;
    next_ = fraction + 0.1;
    last_ = now;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const int width = 24, filled = static_cast<int>(fraction * width + 0.5);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "%s%s [%s] %5.1f%%  frame %zu / %zu  %.1f s%s", tty_ ? "\r" : "",
                 label_.c_str(), bar.c_str(), 100 * fraction, done, total_, wall,
                 tty_ ? "  " : "\n");
    if (tty_ && done == total_) std::fputc('\n', stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  std::size_t total_;
  bool enabled_, tty_;
  Clock::time_point start_, last_{};
  double next_ = 0;
};

}  // namespace

io::TrajectoryInfo trajectoryInfo(const io::Scene& scene, std::string provenance) {
  io::TrajectoryInfo info;
  info.particles = static_cast<std::size_t>(scene.sim.particles);
  info.sigma = scene.sim.material.sigma;
  info.mass = scene.sim.material.mass;
  info.pan = scene.sim.pan;
  info.provenance = std::move(provenance);
  return info;
}

int exportSnapshots(const ExportOptions& options) {
  namespace fs = std::filesystem;
  const auto format = io::trajectoryFormatFromName(options.format);
  if (!format)
    throw InputError("export --format: \"" + options.format +
                     "\" is not a format (valid: " + io::trajectoryFormatNames() + ")");
  io::SnapshotReader reader(options.snapshots);
  if (reader.frameCount() == 0)
    throw InputError("snapshot file " + options.snapshots + ": no frames to export");
  const io::SnapshotHeader& h = reader.header();
  // The pan comes from the header (what the frames were simulated with); the
  // lid, which the header does not hold, from the embedded scene.
  const io::Scene scene =
      io::parseEmbeddedScene(h.scene_text, options.snapshots + " (embedded scene)");
  io::TrajectoryInfo info = trajectoryInfo(scene, options.command_line);
  info.particles = static_cast<std::size_t>(h.particle_count);
  info.sigma = h.sigma;
  info.mass = h.mass;
  info.pan.frequency = h.frequency;
  info.pan.phase_shift = h.phase_shift;
  info.pan.tilt = h.tilt;
  info.pan.orbit_radius = h.orbit_radius;
  info.pan.radius = h.pan_radius;

  const io::FrameRange range =
      options.frames.empty()
          ? io::FrameRange{0, reader.frameCount(), 1}
          : io::parseFrameRange(options.frames, reader.frameCount(), "export --frames");
  const fs::path out = options.out_dir.empty() ? fs::path(options.snapshots).parent_path()
                                               : fs::path(options.out_dir);
  const std::string stem = fs::path(options.snapshots).stem().string();
  // Never replace files panflow did not write (io::claimOutputFolder).
  io::claimOutputFolder(out.empty() ? "." : out.string(),
                        {stem + ".extxyz", stem + ".lammpstrj", stem + ".pvd", stem});
  auto writer = io::makeTrajectoryWriter(*format, out.empty() ? fs::path(".") : out, stem, info);
  FrameProgress progress("export " + options.format, range.size(), options.progress);
  std::size_t done = 0;
  for (std::size_t i = range.start; i < range.stop; i += range.step) {
    writer->write(reader.read(i), i);
    progress.update(++done);
  }
  writer->commit();
  std::fprintf(stderr, "panflow export: %s of %s to %s\n", counted(done, "frame").c_str(),
               options.snapshots.c_str(), writer->path().string().c_str());
  return 0;
}

}  // namespace panflow::app
