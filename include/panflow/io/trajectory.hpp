// Trajectory files in the formats other particle tools open: extended XYZ
// (OVITO, ASE), LAMMPS dump (LAMMPS read_dump, OVITO) and VTK XML PolyData
// with a .pvd time series (ParaView), the pan as its own mesh per frame.
// Writers stream: one frame in, one frame out, nothing kept between frames.
// Layouts: docs/export.md.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "panflow/sim/frame.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::io {

enum class TrajectoryFormat { Extxyz, Lammps, Vtk };

// "extxyz", "lammps", "vtk"; nullopt for anything else.
std::optional<TrajectoryFormat> trajectoryFormatFromName(std::string_view name);
const char* trajectoryFormatName(TrajectoryFormat format);
// The valid names, for error messages: "extxyz, lammps, vtk".
std::string trajectoryFormatNames();

// What every frame of a trajectory shares: particle size and mass, the pan
// (geometry and drive, for its pose at each frame), and where it came from.
struct TrajectoryInfo {
  std::size_t particles = 0;
  double sigma = 0;        // [m]
  double mass = 0;         // [kg]
  sim::PanParams pan;      // drive_start is irrelevant: poses come from each frame's drive time
  std::string provenance;  // one line, e.g. "panflow 0.2.0 export run/snapshots.pfs"
};

// Files a writer makes in `dir` from `stem`:
//   extxyz: <stem>.extxyz (all frames);
//   lammps: <stem>.lammpstrj (all frames);
//   vtk:    <stem>.pvd and <stem>/particles_<k>.vtp, <stem>/pan_<k>.vtp.
// Nothing appears under these names before commit(): single files go through
// an AtomicFile, the VTK frames into "<stem>.tmp.<pid>/", renamed at commit.
class TrajectoryWriter {
 public:
  virtual ~TrajectoryWriter() = default;
  // `index` is the frame's number in its source (the .pfs frame index, or
  // the run's snapshot count); it becomes the LAMMPS timestep and the VTK
  // file number.
  virtual void write(const sim::Frame& frame, std::size_t index) = 0;
  virtual void commit() = 0;
  // The main file (the .extxyz, .lammpstrj or .pvd).
  virtual std::filesystem::path path() const = 0;
};

std::unique_ptr<TrajectoryWriter> makeTrajectoryWriter(TrajectoryFormat format,
                                                       const std::filesystem::path& dir,
                                                       const std::string& stem,
                                                       const TrajectoryInfo& info);

// The pan's surfaces at one drive time as a triangle-free polygon mesh in the
// lab frame: bottom disc (one polygon), side wall (quads up to the lid's
// height, or lid_height when there is no lid), lid (one polygon, if any).
// `segments` points on each circle.
struct PanMesh {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> polygons;
  std::vector<int> part;  // per polygon: 0 bottom, 1 side wall, 2 lid
};
PanMesh panMesh(const sim::PanParams& pan, double drive_time, int segments = 64);

// Frames start, start + step, ... below stop.
struct FrameRange {
  std::size_t start = 0, stop = 0, step = 1;
  std::size_t size() const { return stop > start ? (stop - start + step - 1) / step : 0; }
};

// Parses a Python-style frame range "START:STOP:STEP" (each part optional,
// STOP exclusive, negative START/STOP count from the end, STEP >= 1) against
// `count` frames; START:STOP beyond the file are clipped as in Python. Throws
// InputError naming `what`, the text and the valid form otherwise.
FrameRange parseFrameRange(const std::string& text, std::size_t count, const std::string& what);

}  // namespace panflow::io
