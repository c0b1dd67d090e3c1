// `panflow figure`: the command line of makeFigure (figure_cmd.hpp).
#include "cli_options.hpp"
#include "command.hpp"
#include "figure_cmd.hpp"

namespace panflow::app {
namespace {

FigureOptions options;
std::string kind;

void addOptions(CLI::App& command) {
  command.add_option("SCENE", options.scene, "scene file (default: the built-in default scene)");
  command.add_option("--kind", kind, "velocity-bottom | velocity-section | pressure | slice")
      ->required()
      ->check(CLI::IsMember(figureKinds()));
  command.add_option("--from", options.from,
                     "average saved snapshots (.pfs) instead of simulating");
  command
      .add_option("--snapshots", options.snapshots,
                  "frames averaged for velocity fields (default 400 = the paper's 0.4 s at 1 ms)")
      ->check(positiveNumber());
  command.add_option("--azimuth", options.azimuth_deg,
                     "section azimuth in degrees (lab frame; default 0: the x-z plane)");
  command.add_flag("--follow-normal", options.follow_normal,
                   "section turns with the azimuth of the pan normal");
  addSetOption(command, options.sets);
  command
      .add_option("--duration", options.duration,
                  "driven time to simulate [s] (default: the scene's run.duration, 4 s in the "
                  "default scene)")
      ->check(positiveNumber());
  command
      .add_option("--revolutions", options.revolutions,
                  "pressure: pan revolutions averaged after the 2 s transient (the paper: 300; "
                  "sets run.duration); default: all the run gives")
      ->check(positiveNumber());
  command.add_option("--out", options.out_dir, "output folder");
  addFormatArg(command, options.formats);
  addQuietFlag(command, options.progress);
}

int run() {
  options.kind = parseFigureKind(kind);
  return makeFigure(options);
}

const CommandRegistration registration{Command{
    "figure",
    "Draw one of the paper's field figures of a state point (docs/model.md M5) and write "
    "<kind>.png and the field as <kind>.csv (cell centres, values, sample counts) under "
    "output/<scene>/ (or --out). Simulates SCENE (default: built-in) unless --from gives a "
    "snapshot file. Kinds: velocity-bottom (mean velocity of the layer nearest the bottom, seen "
    "from above), velocity-section (in-plane velocity of a vertical slab one sigma thick through "
    "the centre, direction only), pressure (contact-zone pressure in the frame turning with "
    "omega t, with the azimuth of its maximum), slice (the slab's particles with its velocity).",
    50, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
