// `panflow export`: the command line of exportSnapshots (export_cmd.hpp).
#include "cli_options.hpp"
#include "command.hpp"
#include "export_cmd.hpp"
#include "panflow/io/provenance.hpp"

namespace panflow::app {
namespace {

ExportOptions options;

void addOptions(CLI::App& command) {
  command.add_option("SNAPSHOTS", options.snapshots, "snapshot file (.pfs)")->required();
  command.add_option("--format", options.format, "extxyz, lammps or vtk")->required();
  command
      .add_option("--frames", options.frames,
                  "frames to export, START:STOP:STEP as in Python (STOP excluded, each part "
                  "optional, negative counts from the end), e.g. ::10 or 100:; default all")
      ->type_name("START:STOP:STEP");
  command.add_option("--out", options.out_dir, "output folder (default: the snapshot file's)");
  addQuietFlag(command, options.progress);
}

int run() {
  options.command_line = io::provenanceLine();
  return exportSnapshots(options);
}

const CommandRegistration registration{Command{
    "export",
    "Write saved snapshots (a .pfs file) in a format other tools open: extxyz (extended XYZ: "
    "OVITO, ASE), lammps (LAMMPS dump: read_dump, OVITO) or vtk (one VTK PolyData .vtp per "
    "frame for the particles and one for the pan, with a .pvd time series: ParaView). Files: "
    "<stem>.extxyz, <stem>.lammpstrj or <stem>.pvd + <stem>/ in the snapshot file's folder "
    "(or --out); layouts in docs/export.md.",
    40, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
