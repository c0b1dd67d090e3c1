// Figures of a parameter sweep over the forcing plane (f [Hz], alpha [deg]),
// model.md M5's "omega_t and omega_r against alpha at fixed f; the phase
// diagram of regimes in the (f, alpha) plane with the direction of each
// circulation marked", drawn on the CPU in the style of figure.hpp:
//   - circulationFigure: period-averaged omega_t (top) and omega_r (below)
//     against alpha, one series per frequency, +-1 standard error bars;
//   - phaseDiagram: the regime of each point as a filled region of the
//     (alpha, f) plane, the omega_t = 0 line, a marker per point for the
//     tangential direction;
//   - thumbnailAtlas: one stroboscopic thumbnail per point on the same grid.
//
// Grid. The points are taken to lie on a product grid of distinct
// frequencies x distinct alphas (gaps allowed): values are grouped when they
// differ by at most 1e-9 relative (sweepGrid). A point owns the rectangle
// half-way to its neighbours on each axis; the outermost ones extend half
// their spacing outwards; an axis with a single value spans its full range
// (SweepFigureInfo::alpha_min..alpha_max, frequency_min..frequency_max).
//
// Regime classes and their colours (fill: the phase diagram's regions, light
// so that markers and the omega_t = 0 line read over them; ink: the atlas
// frames and labels, the legend's swatch outlines):
//   class            regime / radial ("M5", regime.hpp)    fill           ink
//   Heap             heap                                  (238,220,178)  (166,124,42) sand
//   ToroidalInward   toroidal, radial "inward" (omega_r<0)  (189,214,240)  (33,102,172) blue
//   ToroidalOutward  toroidal, radial "outward" (omega_r>0) (250,196,170)  (196,72,32) orange-red
//   ToroidalUnclear  toroidal, radial "none"               (221,204,236)  (118,72,156) violet
//   Gas              gas                                   (200,232,196)  (46,132,62) green
//   TwoRoll          two-roll                              (184,230,228)  (16,120,128) teal
//   Borderline       borderline                            (246,238,160)  (150,128,20) yellow
//   NotClassified    completed, too short to classify      (246,246,246)  (92,112,140) slate,
//                                                                         dotted
//   Failed           not completed                         (222,222,222)  (110,110,110) grey,
//                                                                         with an X
// Grid nodes without a point stay white.
#pragma once

#include <string>
#include <vector>

#include "panflow/analysis/state_point.hpp"
#include "panflow/core/image.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/figures/plot.hpp"

namespace panflow::figures {

enum class RegimeClass {
  Heap,
  ToroidalInward,
  ToroidalOutward,
  ToroidalUnclear,
  Gas,
  TwoRoll,
  Borderline,
  NotClassified,  // completed, but too few periods after the transient to classify
  Failed
};

RegimeClass regimeClass(const analysis::StatePointResult& point);
Rgba regimeFill(RegimeClass regime_class);
Rgba regimeInk(RegimeClass regime_class);
// The atlas label: "H", "T-in", "T-out", "T", "G", "2R", "?", "n/c", "fail".
const char* regimeShortLabel(RegimeClass regime_class);
// The legend text: "heap", "toroidal, radial inward", ...
const char* regimeLegendName(RegimeClass regime_class);

// The product grid the points lie on.
struct SweepGrid {
  std::vector<double> frequencies;                // distinct values, ascending [Hz]
  std::vector<double> alphas;                     // distinct values, ascending [deg]
  std::vector<int> frequency_index, alpha_index;  // per point
  // The point at grid node (fi, ai), -1 if none. Several points on one node:
  // the last completed one, else the last one.
  std::vector<int> node_point;  // [ai + alphas.size() * fi]
  int pointAt(int fi, int ai) const {
    return node_point[static_cast<std::size_t>(ai) + alphas.size() * static_cast<std::size_t>(fi)];
  }
};
// Groups values that differ by at most relative_tolerance x max(|a|, |b|)
// (a group takes its smallest value). Non-finite f or alpha: panflow::Error.
SweepGrid sweepGrid(const std::vector<analysis::StatePointResult>& points,
                    double relative_tolerance = 1e-9);
// The n + 1 cell edges of n ascending values: half-way between neighbours,
// the outermost half a spacing outside; a single value: {full_min,
// full_max} widened to contain it. Empty for no values.
std::vector<double> cellEdges(const std::vector<double>& values, double full_min, double full_max);
// The n + 1 edges of cells centred on n ascending values that stay within the
// grid: half-way between neighbours, the outermost on the first and last
// values (no region past a point that ran); a single value: value +-
// single_half_width. Empty for no values.
std::vector<double> gridEdges(const std::vector<double>& values, double single_half_width);
// A classified point whose classification is borderline (|confidence| < 2,
// see analysis/regime.hpp); a point not classified made no call at all.
bool isBorderline(const analysis::StatePointResult& point);

struct SweepFigureInfo {
  std::string title;     // e.g. "N = 2175, A_c = 0.5 σ, γ = 1.5°"
  std::string subtitle;  // optional second line
  int width = 1400;
  int height = 0;  // 0: automatic (the atlas: from atlas_cell_px)
  FigureStyle style;
  // The alpha axis of the circulation figure, and the range a single alpha
  // or frequency spans in the phase diagram and atlas (M4: 5 to 55 Hz).
  double alpha_min = 0, alpha_max = 360;
  double frequency_min = 5, frequency_max = 55;
  // Circulation figure: up to this many frequencies get a legend entry each
  // (colours: Okabe & Ito's palette for up to 6, else viridis over
  // [0, 0.9] by frequency); more get viridis over the frequency range and a
  // colour bar for f.
  int max_legend_series = 10;
  // Atlas: cell width [px] (height from the thumbnails' aspect ratio); 0:
  // cells fitted to `width`.
  int atlas_cell_px = 160;
  // Atlas: the thumbnails colour particles by this many tracer bands of
  // initial radius (bandColour(0) at the centre): the legend gets a swatch
  // per band under the regime tags. 0: no tracer key.
  int atlas_tracer_bands = 0;
};

// Where a sweep figure put its plots (the figures use exactly this layout).
struct SweepFigureLayout {
  int width = 0, height = 0;
  // circulationFigure: {omega_t panel, omega_r panel}; the others: one.
  std::vector<PlotAxes> panels;
  Rect legend;  // where the legend or colour bar goes (right of the plots)
  SweepGrid grid;
  // Phase diagram and atlas: the cell edges along x and y in the panel's data
  // coordinates (the atlas: column / row index +- 0.5).
  std::vector<double> x_edges, y_edges;
};

SweepFigureLayout circulationLayout(const std::vector<analysis::StatePointResult>& points,
                                    const SweepFigureInfo& info);
SweepFigureLayout phaseDiagramLayout(const std::vector<analysis::StatePointResult>& points,
                                     const SweepFigureInfo& info);
SweepFigureLayout atlasLayout(const std::vector<analysis::StatePointResult>& points,
                              const std::vector<Image>& thumbnails, const SweepFigureInfo& info);

// The circulation colour of frequency index fi of n distinct frequencies
// spanning [f_min, f_max] (see SweepFigureInfo::max_legend_series).
Rgba seriesColour(double frequency, int fi, int n, double f_min, double f_max,
                  const SweepFigureInfo& info);

// The paper's circulation plot: omega_t (top) and omega_r (below),
// period-averaged [rad/s], against alpha [deg] (ticks every 45 or 90), one
// series per frequency sorted by alpha: lines joining neighbours one grid
// step apart (the smallest alpha difference of the grid; a missing or failed
// point leaves a gap), continued across the plot's edges from the last point
// to the first where the grid closes the circle (last + step = first + 360
// degrees), a disc per point, vertical bars of +-1 standard error (omega_t_se, omega_r_se) with
// caps; a dashed zero line; legend "f = 25.5 Hz" (or a colour bar) right of
// the plots. Failed points and non-finite values are left out. The y range
// of each panel: a nice range covering every mean +- se and 0.
// panflow::Error if there is no completed point or the width is too small.
Canvas circulationFigure(const std::vector<analysis::StatePointResult>& points,
                         const SweepFigureInfo& info);

// The (alpha, f) plane: x = alpha [deg], y = f [Hz]. Each point's cell filled
// with its class colour (failed: grey with an X); the omega_t = 0 contour of
// the omega_t means with nodes at the points (analysis::contourSegments,
// failed or missing points NaN) as a thick dark line; a marker per completed
// point: filled disc for tangential "with" the pan's rotation, open circle
// for "against", small dot for "none"; legend of the classes, line and
// markers present, right of the plot. panflow::Error if points is empty.
Canvas phaseDiagram(const std::vector<analysis::StatePointResult>& points,
                    const SweepFigureInfo& info);

// The phase diagram's cell of each point (what phaseDiagram fills): the
// point's index, its grid node and the pixels of its region, in the order
// of the grid (f ascending, then alpha). A report page lays clickable
// shapes over exactly these (inline_svg.hpp).
struct PhaseCell {
  int point = -1;
  int frequency_index = 0, alpha_index = 0;
  Rect pixels;
};
std::vector<PhaseCell> phaseDiagramCells(const std::vector<analysis::StatePointResult>& points,
                                         const SweepFigureInfo& info);

// thumbnails[i] belongs to points[i] (empty Image or index past the end:
// none). Cells in a grid, column by alpha, row by f (highest at the top),
// each thumbnail scaled to fit its cell keeping its aspect ratio (box filter
// down, bilinear up), framed in the regime's ink colour with its short label;
// alpha values along the bottom, f along the left; legend of the labels.
// panflow::Error if points is empty.
Canvas thumbnailAtlas(const std::vector<analysis::StatePointResult>& points,
                      const std::vector<Image>& thumbnails, const SweepFigureInfo& info);

}  // namespace panflow::figures
