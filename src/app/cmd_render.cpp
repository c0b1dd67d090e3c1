// `panflow render`: the command line of renderSnapshots (render_snapshots.hpp).
#include "cli_options.hpp"
#include "command.hpp"
#include "render_snapshots.hpp"

namespace panflow::app {
namespace {

RenderOptions options;

void addOptions(CLI::App& command) {
  command.add_option("SNAPSHOTS", options.snapshots, "snapshot file (.pfs)")->required();
  command.add_option("--scene", options.scene, "scene file to use instead of the embedded one");
  addSetOption(command, options.sets);
  command.add_option("--out", options.out_dir, "output folder (default: the snapshot file's)");
  addQuietFlag(command, options.progress);
}

int run() {
  return renderSnapshots(options);
}

const CommandRegistration registration{Command{
    "render",
    "Re-render saved snapshots (a .pfs file written by simulate) with other camera, colour or "
    "time settings, without simulating: movie.mp4 and poster.png (render.movie and "
    "render.poster; with both false there is nothing to render and it is refused). The scene "
    "stored in the snapshot file is used unless --scene is given; --set changes it (e.g. --set "
    "render.camera.preset=top --set render.colour=height; presets oblique, top, side, cut-away, "
    "free).",
    30, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
