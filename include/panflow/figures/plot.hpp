// Plots with independent x and y scales (figure.hpp's Axes has one scale for
// both directions, right for fields in metres but not for, say, omega [rad/s]
// against alpha [degrees]). Same look as the figures of figure.hpp: framed
// plot area, outward ticks, tick labels, axis labels, title and subtitle.
//
// Pixels as in overlay2d.hpp: pixel (i, j) is centred at (i, j), y down; data
// y runs up. x_min lies on the left edge of the plot's first column
// (plot.x - 0.5), y_max on the top edge of its first row (plot.y - 0.5).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/figures/overlay2d.hpp"
#include "panflow/figures/text.hpp"

namespace panflow::figures {

struct PlotLayoutOptions {
  std::string title, subtitle;
  std::string x_label, y_label;
  // Major tick step per axis; 0: niceStep for about one tick per
  // style.tick_spacing_px pixels of that axis.
  double x_tick_step = 0, y_tick_step = 0;
  // Explicit ticks replace the stepped ones when non-empty (e.g. one per
  // grid column). Their labels: as given (same size), or empty for each
  // value printed exactly (printf %.6g, true minus sign: "7.5", "−15").
  std::vector<double> x_tick_values, y_tick_values;
  std::vector<std::string> x_tick_labels, y_tick_labels;
  // false: tick marks without labels along x (an upper panel sharing x).
  bool show_x_tick_labels = true;
  // Pixels kept free right of the plot (a legend, a colour bar), beyond the
  // frame and a gap; PlotAxes::reserved says where.
  int right_reserve = 0;
  // The left margin (area edge to the plot) is at least this: stacked
  // panels with the same value line up.
  int min_left = 0;
  FigureStyle style;
  const Font* font = nullptr;  // nullptr: figureFont(); must outlive the PlotAxes
};

// Maps data coordinates (x right, y up) onto the pixel rect `plot`, each
// direction with its own scale.
struct PlotAxes {
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  // data range
  Rect plot;                                          // pixels of the data range
  double x_scale = 1;                                 // pixels per x unit
  double y_scale = 1;                                 // pixels per y unit
  std::string title, subtitle, x_label, y_label;
  double x_tick_step = 0, y_tick_step = 0;  // as in PlotLayoutOptions
  std::vector<double> x_tick_values, y_tick_values;
  std::vector<std::string> x_tick_labels, y_tick_labels;
  bool show_x_tick_labels = true;
  Rect reserved;  // the room right of the plot (empty: none)
  FigureStyle style;
  const Font* font = nullptr;

  // Axes filling `area`: the plot takes what the title block, ticks, labels
  // and right_reserve leave. panflow::Error unless x_min < x_max and y_min <
  // y_max (finite), the explicit tick labels match their values, and the plot
  // gets at least 16 px each way.
  static PlotAxes layout(const Rect& area, double x_min, double x_max, double y_min, double y_max,
                         const PlotLayoutOptions& options = {});
  // The pixels layout() puts around the plot: area size minus plot size,
  // (width, height). Independent of the area when both axes have explicit
  // ticks or fixed steps; otherwise the value for `area`.
  static std::pair<int, int> decoration(const Rect& area, double x_min, double x_max, double y_min,
                                        double y_max, const PlotLayoutOptions& options = {});

  const Font& textFont() const { return font ? *font : figureFont(); }
  double pixelX(double x) const { return plot.x - 0.5 + (x - x_min) * x_scale; }
  double pixelY(double y) const { return plot.bottom() - 0.5 - (y - y_min) * y_scale; }
  double dataX(double px) const { return x_min + (px - plot.x + 0.5) / x_scale; }
  double dataY(double py) const { return y_min + (plot.bottom() - 0.5 - py) / y_scale; }

  // The step in use (explicit ticks: their smallest gap).
  double xTickStep() const;
  double yTickStep() const;
  std::vector<double> xTicks() const;
  std::vector<double> yTicks() const;
  std::vector<std::string> xTickLabels() const;  // one per xTicks()
  std::vector<std::string> yTickLabels() const;
};

// Frame just outside axes.plot, outward ticks (value v at column
// lround(pixelX(v)) below the frame, row lround(pixelY(v)) left of it), tick
// labels, axis labels (y reading upwards), title and subtitle centred over
// the plot. Draw it after the data.
void drawPlotAxes(Canvas& canvas, const PlotAxes& axes);

// [lo, hi] widened by `pad` of its width on each side and then outward to
// multiples of niceStep(lo', hi', target). lo == hi: a unit range about it.
// Non-finite bounds: [0, 1].
std::pair<double, double> niceRange(double lo, double hi, int target = 5, double pad = 0.04);

}  // namespace panflow::figures
