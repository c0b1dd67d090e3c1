#include "sweep_outputs.hpp"

#include <cstdio>
#include <functional>

#include "figure_files.hpp"
#include "interrupt.hpp"
#include "panflow/figures/sweep_figures.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/sweep_io.hpp"
#include "report.hpp"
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

bool writeSweepOutputs(const fs::path& dir, const io::Scene& base,
                       const std::vector<analysis::StatePointResult>& points,
                       const std::vector<figures::FigureFormat>& formats, bool with_report) {
  const fs::path csv = dir / "sweep.csv";
  // sweep.csv says that the sweep is finished: the earlier outputs go first
  // (else the earlier page and atlas would stay beside the new files after a
  // forced exit or a failed write), the new sweep.csv is written after the
  // rest, and a forced exit (interrupt.hpp) removes it while the page is made
  // from it.
  removeSweepOutputs(dir);
  setForcedStopRemoval(csv.string());
  struct ClearRemoval {
    ~ClearRemoval() { clearForcedStopRemoval(); }
  } clear_removal;

  figures::SweepFigureInfo info;
  info.subtitle = sharedParameters(base);
  const std::function<void()> steps[] = {
      [&] { io::writeSweepTimingsCsv((dir / "timings.csv").string(), points); },
      [&] {
        info.title = "Circulation against the phase shift (period-averaged, \u00b1 1 SE)";
        writeFigure(figures::circulationFigure(points, info), dir / "circulation", formats);
      },
      [&] {
        info.title = "Regimes over the forcing plane";
        writeFigure(figures::phaseDiagram(points, info), dir / "phase_diagram", formats);
      },
      [&] {
        std::vector<Image> thumbnails;
        bool any = false;
        for (const analysis::StatePointResult& p : points) {
          if (stopRequested()) return;  // reading them all takes long on a large grid
          thumbnails.emplace_back();
          if (p.thumbnail.empty() || !fs::exists(dir / "points" / p.thumbnail)) continue;
          thumbnails.back() = io::readPng((dir / "points" / p.thumbnail).string());
          any = true;
        }
        if (!any) return removeFigure(dir / "atlas");
        info.title =
            "Stroboscopic thumbnails (top view | section), tracer bands of equal counts by "
            "initial radius";
        info.atlas_tracer_bands = kThumbnailTracerBands;
        writeFigure(figures::thumbnailAtlas(points, thumbnails, info), dir / "atlas", formats);
      },
      [&] { io::writeSweepCsv(csv.string(), points); },
      [&] {
        if (with_report) writeReport(dir);  // reads sweep.csv
      }};
  // A stop seen before an output, or once they are all written (a forced
  // exit may have removed sweep.csv meanwhile), removes them all.
  for (const std::function<void()>& step : steps) {
    if (stopRequested()) break;
    step();
  }
  if (!stopRequested()) return true;
  removeSweepOutputs(dir);
  return false;
}

void removeSweepOutputs(const fs::path& dir) {
  for (const char* name : kTables) fs::remove(dir / name);
  for (const char* name : kFigures) removeFigure(dir / name);
}

}  // namespace panflow::app
