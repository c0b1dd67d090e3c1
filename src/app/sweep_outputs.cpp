#include "sweep_outputs.hpp"

#include <cstdio>

#include "figure_files.hpp"
#include "panflow/figures/sweep_figures.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/sweep_io.hpp"
#include "thumbnail.hpp"

namespace panflow::app {

namespace fs = std::filesystem;

namespace {
// index.html (the report page) goes with them: it shows the combined files.
const char* const kTables[] = {"sweep.csv", "timings.csv", "index.html"};
const char* const kFigures[] = {"circulation", "phase_diagram", "atlas"};

// "N = 2175, R = 12.5 σ, lid 20 σ": what the points share.
std::string sharedParameters(const io::Scene& s) {
  const double sigma = s.sim.material.sigma;
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "%s: N = %ld, R = %.3g \u03c3, A_c = %.3g \u03c3, \u03b3 = %.3g\u00b0, %s, %.3g s per point",
      s.name.c_str(), s.sim.particles, s.sim.pan.radius / sigma, s.sim.pan.orbit_radius / sigma,
      s.sim.pan.tilt * 180 / kPi, s.sim.pan.has_lid ? "lid" : "no lid", s.run.duration);
  return buf;
}
}  // namespace

void writeSweepOutputs(const fs::path& dir, const io::Scene& base,
                       const std::vector<analysis::StatePointResult>& points,
                       const std::vector<figures::FigureFormat>& formats) {
  io::writeSweepCsv((dir / "sweep.csv").string(), points);
  io::writeSweepTimingsCsv((dir / "timings.csv").string(), points);

  figures::SweepFigureInfo info;
  info.subtitle = sharedParameters(base);
  info.title = "Circulation against the phase shift (period-averaged, \u00b1 1 SE)";
  writeFigure(figures::circulationFigure(points, info), dir / "circulation", formats);
  info.title = "Regimes over the forcing plane";
  writeFigure(figures::phaseDiagram(points, info), dir / "phase_diagram", formats);

  std::vector<Image> thumbnails;
  bool any = false;
  for (const analysis::StatePointResult& p : points) {
    thumbnails.emplace_back();
    if (p.thumbnail.empty() || !fs::exists(dir / "points" / p.thumbnail)) continue;
    thumbnails.back() = io::readPng((dir / "points" / p.thumbnail).string());
    any = true;
  }
  if (any) {
    info.title =
        "Stroboscopic thumbnails (top view | section), tracer bands of equal counts by initial "
        "radius";
    info.atlas_tracer_bands = kThumbnailTracerBands;
    writeFigure(figures::thumbnailAtlas(points, thumbnails, info), dir / "atlas", formats);
  } else {
    removeFigure(dir / "atlas");
  }
}

void removeSweepOutputs(const fs::path& dir) {
  for (const char* name : kTables) fs::remove(dir / name);
  for (const char* name : kFigures) removeFigure(dir / name);
}

}  // namespace panflow::app
