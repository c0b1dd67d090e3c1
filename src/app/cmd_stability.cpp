// `panflow stability`: the command line of stability (stability.hpp).
#include "cli_options.hpp"
#include "command.hpp"
#include "stability.hpp"

namespace panflow::app {
namespace {

StabilityOptions options;

void addOptions(CLI::App& command) {
  command.add_option("SCENE", options.scene, "scene file (default: the built-in default)");
  command.add_option("--f", options.f_axis, "frequencies [Hz]: list or start:stop:count")
      ->capture_default_str();
  command.add_option("--duration", options.duration, "driven time per run [s]")
      ->capture_default_str()
      ->check(positiveNumber());
  command
      .add_option("--slow-events", options.slow_events,
                  "events per particle per simulated second above which a run is 'slow'")
      ->capture_default_str()
      ->check(positiveNumber());
  command.add_flag("--quick", options.quick, "tiny bed (300 particles, R = 6 sigma)");
  command.add_flag(
      "--validate", options.validate,
      "validation mode in every run (overlaps and containment after every event; slow)");
  addFormatArg(command, options.formats);
  addJobArgs(command, options, "output folder (default output/<scene>/stability)");
}

int run() {
  options.self = selfPath();
  return stability(options);
}

const CommandRegistration registration{Command{
    "stability",
    "Where methods fail: run each method setting known to break (event-driven without the TC "
    "model, constant restitution, low bottom restitution, a loose root tolerance; DEM with too "
    "large a step or too soft a spring) next to the working defaults over a set of frequencies, "
    "and map which runs stay valid, which get slow (event rates exploding) and which stop with "
    "a diagnosis: stability.png and stability.csv (with each diagnosis) under "
    "output/<scene>/stability/ (or --out). See docs/stability.md.",
    80, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
