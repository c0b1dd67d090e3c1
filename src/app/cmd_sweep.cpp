// `panflow sweep`: the command line of sweep (sweep.hpp).
#include "cli_options.hpp"
#include "command.hpp"
#include "panflow/io/scene.hpp"
#include "sweep.hpp"

namespace panflow::app {
namespace {

SweepOptions options;
bool no_thumbnails = false;
double duration = -1;

void addOptions(CLI::App& command) {
  command.add_option("SCENE", options.scene, "scene file (default: the built-in default scene)");
  command
      .add_option("--f", options.f_axis,
                  "frequencies [Hz]: start:stop:count (both ends included) or a list a,b,c")
      ->capture_default_str();
  command
      .add_option("--alpha", options.alpha_axis,
                  "phase shifts [deg]: start:stop:count (a whole turn leaves out the end, which "
                  "is the start again) or a list")
      ->capture_default_str();
  command.add_option("--duration", duration, "driven time per point [s] (overrides run.duration)")
      ->check(positiveNumber());
  command
      .add_option("--replicas", options.replicas,
                  "seeds per point (run.seed, run.seed + 1, ...): the measures are their mean, "
                  "with errors that include the seed-to-seed spread, and the regime uses them")
      ->check(CLI::Range(1, 1000));
  command.add_flag("--retry-failed", options.retry_failed,
                   "run again the points recorded as failed");
  command.add_flag("--no-thumbnails", no_thumbnails, "no thumbnails (and no atlas)");
  command.add_flag("--movies", options.movies,
                   "also a short stroboscopic clip per point (points/<...>/clip.mp4, one frame "
                   "per pan period after the transient)");
  command.add_flag("--report", options.report,
                   "also write index.html, the sweep's report page (when the grid is complete)");
  addFormatArg(command, options.formats);
  addJobArgs(command, options, "sweep folder (default output/<scene>/sweep)");
}

int run() {
  options.thumbnails = !no_thumbnails;
  if (duration > 0) options.sets.push_back(io::setting("run.duration", duration));
  options.self = selfPath();
  return sweep(options);
}

const CommandRegistration registration{Command{
    "sweep",
    "Run a grid of state points over the forcing plane (f, alpha) and write under "
    "output/<scene>/sweep/ (or --out): points/<f..._a...>.toml per point (measures with block "
    "standard errors, regime, reason; written atomically), points/<...>/ (summary, resolved "
    "scene, thumbnail), sweep.csv (all points), timings.csv, circulation.png (omega_t, omega_r "
    "against alpha per f), phase_diagram.png (regimes over (f, alpha)) and atlas.png (the "
    "thumbnails at their (f, alpha)); with --movies a stroboscopic clip per point, with --report "
    "index.html (the report page). A sweep started again skips the points already done. Under "
    "mpirun (when built with MPI) the ranks share the points. See docs/sweep.md.",
    60, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
