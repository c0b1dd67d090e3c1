// `panflow run`: simulate and render in one pass (the movie is one more sink).
#include <cstdio>
#include <filesystem>

#include "cli_options.hpp"
#include "command.hpp"
#include "movie.hpp"
#include "report.hpp"
#include "simulate.hpp"

namespace panflow::app {
namespace {

SceneArgs scene_args;
std::string out_dir;
bool progress = true, snapshots = false, serial = false, report = false;

void addOptions(CLI::App& command) {
  addSceneArgs(command, scene_args);
  command.add_option("--out", out_dir, "output folder (default output/<scene name>)");
  command.add_flag("--snapshots", snapshots, "also write snapshots.pfs");
  addQuietFlag(command, progress);
  command.add_flag("--report", report, "also write index.html, the run's report page");
  command.add_flag("--serial", serial,
                   "draw and encode each movie frame in turn with the engine, on one thread "
                   "(slower; the same files)");
}

int run() {
  SceneArgs args = scene_args;
  if (!snapshots) args.sets.insert(args.sets.begin(), io::setting("output.snapshots", false));
  const io::Scene scene = loadScene(args);
  RunOptions options;
  options.progress = progress;
  options.wall_limit = scene_args.wall_limit;
  RunPlan plan = planRun(scene, out_dir);
  FrameSinks movie;
  // No image wanted: no movie sink, so no GL context and no frame drawn.
  if (scene.render.movie || scene.render.poster)
    movie.push_back(makeMovieSink(scene, plan.config, plan.out_dir.string(), plan.t0, plan.t_end,
                                  serial ? MovieThreading::Serial : MovieThreading::Pipelined));
  const int code = runPlanned(plan, std::move(movie), options).exit_code;
  // A failed run's page shows its diagnosis; an interrupted run gets none.
  if (report && (code == 0 || code == 2)) {
    const std::filesystem::path page =
        writeReport(out_dir.empty() ? std::filesystem::path("output") / scene.name
                                    : std::filesystem::path(out_dir));
    if (progress) std::fprintf(stderr, "report: %s\n", page.string().c_str());
  }
  return code;
}

const CommandRegistration registration{Command{
    "run",
    "Simulate a scene and render it in one pass (the engine queues the movie's frames for a "
    "render thread, which hands the images to an encoder thread): writes under output/<scene>/ (or "
    "--out) movie.mp4 (H.264, settings in [render]), poster.png (the last movie frame), "
    "measures.csv, period_measures.csv, summary.toml and scene.resolved.toml (and index.html, the "
    "report page, with --report). Without SCENE: the built-in default scene.",
    20, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
