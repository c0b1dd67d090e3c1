// `panflow simulate`: a scene -> its snapshots, measures and summary.
#include "cli_options.hpp"
#include "command.hpp"
#include "simulate.hpp"

namespace panflow::app {
namespace {

SceneArgs scene_args;
std::string out_dir;
bool progress = true;
int replicas = 1;

void addOptions(CLI::App& command) {
  addSceneArgs(command, scene_args);
  command.add_option("--out", out_dir, "output folder (default output/<scene name>)");
  addQuietFlag(command, progress);
  command
      .add_option("--replicas", replicas,
                  "run the scene with K seeds (run.seed, run.seed + 1, ...) into replica-<k>/ "
                  "and write the combined measures and regime to summary.toml")
      ->check(CLI::Range(1, 1000));
}

int run() {
  const io::Scene scene = loadScene(scene_args);
  RunOptions options;
  options.progress = progress;
  options.wall_limit = scene_args.wall_limit;
  const RunOutcome outcome = replicas > 1 ? simulateReplicas(scene, out_dir, options, replicas)
                                          : simulate(scene, out_dir, options);
  return outcome.exit_code;
}

const CommandRegistration registration{Command{
    "simulate",
    "Simulate a scene and write under output/<scene>/ (or --out): scene.resolved.toml (every "
    "value used), snapshots.pfs (docs/snapshot-format.md), measures.csv (omega_t, omega_r, "
    "energies, heights, events by kind per snapshot), period_measures.csv (period-averaged "
    "omega_t, omega_r) and summary.toml (events, events/s, wall time per simulated second, "
    "failures). Exit status: 0 ok, 1 bad input, 2 physics failure, 130 interrupted.",
    10, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
