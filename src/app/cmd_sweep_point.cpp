// `panflow sweep-point`: one state point of a sweep, chart or stability map,
// what each worker process runs (job_pool.hpp); not listed by --help.
#include "command.hpp"
#include "job_pool.hpp"

namespace panflow::app {
namespace {

SweepPointOptions options;
bool no_thumbnail = false;

void addOptions(CLI::App& command) {
  command.add_option("SCENE", options.scene, "scene file");
  command.add_option("--set", options.sets, "override a scene value (repeatable)");
  command.add_option("--out", options.out_dir, "the point's folder")->required();
  command.add_flag("--no-thumbnail", no_thumbnail, "no thumbnail");
  command.add_flag("--movie", options.movie, "a stroboscopic clip (clip.mp4)");
}

int run() {
  options.thumbnail = !no_thumbnail;
  return sweepPoint(options);
}

const CommandRegistration registration{
    Command{"sweep-point", "One state point of a sweep (what `sweep` runs in each worker process).",
            90, false, addOptions, run}};

}  // namespace
}  // namespace panflow::app
