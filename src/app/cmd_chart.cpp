// `panflow chart`: the command line of chart (chart.hpp).
#include "chart.hpp"
#include "cli_options.hpp"
#include "command.hpp"

namespace panflow::app {
namespace {

ChartOptions options;

void addOptions(CLI::App& command) {
  command.add_option("SCENE", options.scenes,
                     "scenes, one state point each (default: the built-in points)");
  command
      .add_option("--duration", options.duration, "driven time per run [s] (default: the scene's)")
      ->check(positiveNumber());
  command
      .add_option("--reference-factor", options.reference_factor,
                  "the reference runs this many times longer (default 3)")
      ->check(CLI::Range(1.0, 100.0));
  command.add_flag("--quick", options.quick,
                   "tiny configuration (300 particles, 2 points, 6 settings)");
  addFormatArg(command, options.formats);
  addJobArgs(command, options,
             "output folder (default output/chart, or output/<scene>/chart for one SCENE)");
}

int run() {
  options.self = selfPath();
  return chart(options);
}

const CommandRegistration registration{Command{
    "chart",
    "Speed against accuracy: run each method and level of modelling (event-driven exact, looser "
    "root tolerance, vertical wall, small-angle bottom, smooth spheres, smaller pan, shorter "
    "run; soft-sphere DEM at several steps and stiffnesses) at representative state points "
    "(heap, toroidal inward and outward, gas; or one per SCENE) and compare each with a longer "
    "exact reference: chart.png, chart.csv and chart.md (the table of docs/accuracy.md) under "
    "output/chart/ (or --out). Runs are kept: a chart started again reuses them.",
    70, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
