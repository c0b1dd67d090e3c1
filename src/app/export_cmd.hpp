// `panflow export`: a snapshot file (.pfs) as extended XYZ, LAMMPS dump or
// VTK PolyData + .pvd (io/trajectory.hpp), streamed frame by frame.
#pragma once

#include <string>

#include "panflow/io/scene.hpp"
#include "panflow/io/snapshot.hpp"
#include "panflow/io/trajectory.hpp"

namespace panflow::app {

struct ExportOptions {
  std::string snapshots;  // .pfs file
  std::string format;     // extxyz | lammps | vtk
  std::string frames;     // START:STOP:STEP, "" = all
  std::string out_dir;    // "" = the snapshot file's folder
  std::string command_line;
  bool progress = true;
};

int exportSnapshots(const ExportOptions& options);

// What a trajectory needs from a scene: particles, size, mass and the pan.
io::TrajectoryInfo trajectoryInfo(const io::Scene& scene, std::string provenance);

}  // namespace panflow::app
