// Figures of `panflow chart` and `panflow stability` (analysis/method_comparison.hpp),
// drawn on the CPU in the style of figure.hpp and sweep_figures.hpp:
//   - chartFigure: speed against accuracy. One row of panels per state point
//     (in order of first appearance), one column per measure (ChartMeasure):
//     x = cost [wall s per simulated s] on a log10 axis, y = absolute error
//     against the state point's reference (linear, from 0). In each panel:
//     the reference's own +-2 standard errors as a shaded band from 0 to
//     2 x reference_se; one marker per completed setting (shape by method:
//     disc = event-driven, square = DEM; colour per
//     setting, the same in every panel); the reference as a black star at
//     its cost with error 0; a red outline around settings whose regime
//     differs from the reference's; the Pareto front (points not dominated
//     in (cost, error)) joined by a thin dark line. Failed entries draw no
//     marker: the legend lists them greyed ("failed: storm").
//   - stabilityMap: one column per distinct frequency (ascending), one row
//     per setting (grouped by method, each group under a header band with
//     the method's name; methods and settings in order of first appearance);
//     each cell filled by status: valid green, slow amber, failed a shade of
//     red per failure kind with a short code ("storm", "ovl", ...), missing
//     white.
//
// Cost and error are drawn only where they can be: a marker needs a finite
// cost > 0 (log axis) and a finite error; otherwise it is left out of that
// panel (and out of its Pareto front).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "panflow/analysis/method_comparison.hpp"
#include "panflow/core/image.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/figures/plot.hpp"

namespace panflow::figures {

// ---------------------------------------------------------------- chart

// The panel columns of the chart, left to right.
enum class ChartMeasure { OmegaT, OmegaR, ComHeight, Azimuth };
inline constexpr int kChartMeasures = 4;

enum class MarkerShape { Disc, Square, Star };

// Disc for the event-driven method, Square for the DEM.
MarkerShape methodMarker(analysis::Method method);
// The colour of the setting with index i in ChartFigureLayout::settings:
// Okabe & Ito's palette without yellow and vermillion (kept apart from the
// red "regime differs" outline), then darker extras; cycles.
Rgba chartSettingColour(int index);
// The red outline of a marker whose regime differs from the reference's.
inline constexpr Rgba kRegimeDiffersColour{220, 0, 0, 255};
// The fill of the reference's +-2 SE band.
inline constexpr Rgba kReferenceBandColour{214, 222, 235, 255};
// The Pareto-front line.
inline constexpr Rgba kParetoColour{45, 45, 45, 255};

// The absolute error of `entry` in `measure` (com height in units of sigma
// [m]) and the reference's standard error of it (same units).
double chartError(const analysis::ChartEntry& entry, ChartMeasure measure, double sigma);
double chartReferenceSe(const analysis::ChartEntry& entry, ChartMeasure measure, double sigma);

// Indices of the points not dominated in (cost, error): no other point has
// cost <= and error <= with one of them strictly smaller. Sorted by cost
// (ties by error). Non-finite points are skipped; of identical points the
// first counts.
std::vector<int> paretoFront(const std::vector<double>& cost, const std::vector<double>& error);

struct ChartFigureInfo {
  std::string title;     // e.g. "speed against accuracy, N = 2175"
  std::string subtitle;  // optional second line
  int width = 1600;
  int height = 0;         // 0: automatic (plots about 3:4, legend fully shown)
  double sigma = 0.0115;  // particle diameter [m]: bed height errors in sigma
  FigureStyle style;
};

// Where chartFigure put its panels (the figure uses exactly this layout).
struct ChartFigureLayout {
  int width = 0, height = 0;
  std::vector<std::string> points;  // panel rows, in order of first appearance
  // Non-reference settings in order of first appearance: their colour is
  // chartSettingColour(index).
  std::vector<std::string> settings;
  // panels[row * kChartMeasures + column]: x in log10(cost), y the error.
  std::vector<PlotAxes> panels;
  std::vector<int> row_title_baselines;  // per row (the title starts at x = style.margin)
  int x_label_baseline = 0;              // the cost label, centred under the grid of plots
  Rect legend;                           // right of the panels, from the first plot's top
  const PlotAxes& panel(int row, ChartMeasure measure) const {
    return panels[static_cast<std::size_t>(row) * kChartMeasures + static_cast<int>(measure)];
  }
};

// panflow::Error if entries is empty, no entry can be drawn on a log axis
// (completed with a finite cost > 0), the width is below 400 or the height
// leaves no room for the plots.
ChartFigureLayout chartLayout(const std::vector<analysis::ChartEntry>& entries,
                              const ChartFigureInfo& info);
Canvas chartFigure(const std::vector<analysis::ChartEntry>& entries, const ChartFigureInfo& info);
// A row's title: "toroidal inward (f = 25.5 Hz, α = 144°)".
std::string chartRowTitle(const analysis::ChartEntry& entry);

// ---------------------------------------------------------------- stability map

using analysis::StabilityStatus;

// Valid (111,189,104) green, Slow (245,176,45) amber, none (a cell not run)
// white; Failed: a shade of red per kind (storm, overlap, energy, escape,
// nan, and one for any other kind).
Rgba stabilityColour(std::optional<StabilityStatus> status,
                     std::optional<FailureKind> failure_kind = std::nullopt);
// The code written in a failed cell: the kind itself when it fits in
// max_width pixels at size px, else "ovl", "enrg", "esc" (or the first three,
// then one letter of an unknown kind); "" if not even that fits.
std::string failureCode(const Font& font, std::optional<FailureKind> failure_kind, int px,
                        int max_width);

struct StabilityMapInfo {
  std::string title;
  std::string subtitle;
  int width = 1200;
  int height = 0;  // 0: automatic (rows of row_px)
  int row_px = 34;
  FigureStyle style;
};

// One row of the map, top to bottom: a method's header band or a setting.
struct StabilityRow {
  analysis::Method method = analysis::Method::EventDriven;
  std::string setting;  // empty for a header band
  bool header() const { return setting.empty(); }
};

// Where stabilityMap put its cells (the figure uses exactly this layout).
struct StabilityMapLayout {
  int width = 0, height = 0;
  std::vector<double> frequencies;  // columns, ascending
  std::vector<StabilityRow> rows;   // top to bottom, headers included
  // Index into the map's cells drawn at (row, column), -1: missing (or a
  // header row). Several cells on one spot: the last one.
  std::vector<int> cell_index;  // [row * frequencies.size() + column]
  // x: column index, y: rows.size() - 1 - row (row 0 at the top).
  PlotAxes axes;
  Rect legend;
  // The pixels of the cell at (row, column) (header rows: their band).
  Rect cell(int row, int column) const;
  int cellIndex(int row, int column) const {
    return cell_index[static_cast<std::size_t>(row) * frequencies.size() +
                      static_cast<std::size_t>(column)];
  }
  // The row of (method, setting), -1 if none.
  int rowOf(analysis::Method method, const std::string& setting) const;
};

// panflow::Error if cells is empty, a frequency is not finite, the width is
// below 300 or the height leaves no room for the rows.
StabilityMapLayout stabilityLayout(const std::vector<analysis::StabilityCell>& cells,
                                   const StabilityMapInfo& info);
Canvas stabilityMap(const std::vector<analysis::StabilityCell>& cells,
                    const StabilityMapInfo& info);

}  // namespace panflow::figures
