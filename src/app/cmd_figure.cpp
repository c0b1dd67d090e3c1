// `panflow figure`: the command line of makeFigure (figure_cmd.hpp).
#include "cli_options.hpp"
#include "command.hpp"
#include "figure_cmd.hpp"
#include "panflow/core/error.hpp"

namespace panflow::app {
namespace {

FigureOptions options;
std::string kind;
std::string old_snapshots;

void addOptions(CLI::App& command) {
  command.add_option("SCENE", options.scene, "scene file (default: the built-in default scene)");
  command.add_option("--kind", kind, "velocity-bottom | velocity-section | pressure | slice")
      ->required()
      ->check(CLI::IsMember(figureKinds()));
  command.add_option("--from", options.from,
                     "average saved snapshots (.pfs) instead of simulating");
  command
      .add_option("--window", options.window,
                  "velocity kinds: drive time averaged [s], the frames in (end - SECONDS, end] "
                  "(default 0.4: the paper's 400 snapshots 1 ms apart, docs/model.md M5); a "
                  "warning if it reaches into the 2 s transient (M4) or the settle")
      ->type_name("SECONDS")
      ->check(positiveNumber());
  command
      .add_option("--window-end", options.window_end,
                  "velocity kinds: drive time [s] where the window ends (default: the last "
                  "frame, of the run or of --from)")
      ->type_name("DRIVE_TIME")
      ->check(finiteNumber());
  // Once a frame count; refused with what to use instead (it also read as
  // run's --snapshots flag, which means something else).
  command.add_option("--snapshots", old_snapshots)->group("");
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
  if (!old_snapshots.empty())
    throw InputError("--snapshots " + old_snapshots +
                     ": figure no longer counts frames; give the drive time to average instead, "
                     "--window SECONDS (the frames in the last SECONDS of drive; 400 snapshots 1 "
                     "ms apart are --window 0.4) and optionally --window-end DRIVE_TIME");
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
