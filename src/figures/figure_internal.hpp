// Helpers shared by the CPU figures (figure.cpp, plot.cpp, sweep_figures.cpp,
// chart_figures.cpp): number formatting, clipping, rotated text, filled
// shapes, the pieces of the axes layout (title block, tick-label rows and
// columns, the frame with its ticks and labels), grid cells and legends. Not
// installed: an implementation detail of panflow_render. Pixels as in
// overlay2d.hpp: pixel (i, j) is centred at (i, j).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/figures/overlay2d.hpp"
#include "panflow/figures/plot.hpp"
#include "panflow/figures/text.hpp"

namespace panflow::figures::detail {

inline constexpr int kBarWidth = 26;
inline constexpr int kBarGap = 26;       // frame to colour bar
inline constexpr int kTitleGap = 16;     // subtitle (or title) to the frame
inline constexpr int kLineGap = 6;       // title to subtitle
inline constexpr int kTickLabelGap = 5;  // tick to its label
inline constexpr int kLabelGap = 10;     // tick labels to the axis label

// printf of one double.
std::string format(const char* fmt, double v);
// Replaces an ASCII hyphen-minus used as a sign by U+2212 MINUS SIGN.
std::string trueMinus(const std::string& s);
inline double clamp01(double v) {
  return std::clamp(v, 0.0, 1.0);
}
// A value printed exactly (%.6g, true minus sign, never "-0").
inline std::string exact(double v) {
  return trueMinus(format("%.6g", v == 0 ? 0.0 : v));
}
// The index of the group x belongs to: the last group start <= x (groups
// as distinctValues makes them, further apart than the tolerance; below the
// first: 0).
inline int groupIndex(const std::vector<double>& groups, double x) {
  const auto it = std::upper_bound(groups.begin(), groups.end(), x);
  return std::max(0, static_cast<int>(it - groups.begin()) - 1);
}
// The widest of the texts at size px.
inline int widestText(const Font& font, const std::vector<std::string>& texts, int px) {
  int w = 0;
  for (const std::string& t : texts) w = std::max(w, font.width(t, px));
  return w;
}
// The baseline that centres a line of size px vertically in [top, top + h).
inline int centredBaseline(const Font& font, int top, int h, int px) {
  return top + (h + font.ascent(px) - font.descent(px)) / 2;
}
// The distinct values of v, ascending: a value joins the group of the first
// value it is within tol of (relative, with 1 as the smallest scale so 0
// groups); a group takes its smallest value.
inline std::vector<double> distinctValues(std::vector<double> v, double tol) {
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v)
    if (out.empty() || x - out.back() > tol * std::max({std::abs(x), std::abs(out.back()), 1.0}))
      out.push_back(x);
  return out;
}

// Text rotated 90 degrees counter-clockwise (reading upwards): its ink box
// has its left edge at x and is centred vertically on y_centre. Returns the
// rect covered (canvas nullptr: only measures).
Rect drawTextUp(Canvas* canvas, const Font& font, int x, int y_centre, const std::string& text,
                int px, Rgba colour);
// Filled triangle, antialiased by the distance of each pixel centre to the
// nearest edge.
void fillTriangle(Canvas& canvas, double ax, double ay, double bx, double by, double cx, double cy,
                  Rgba colour);
// Antialiased ring of radius r [px] about (cx, cy), width_px wide.
void strokeRing(Canvas& canvas, double cx, double cy, double r, double width_px, Rgba colour);

// ---------------------------------------------------------------- layout pieces

struct Margins {
  int top = 0, bottom = 0, left = 0, right = 0;
};

// panflow::Error "<what>: empty or non-finite data range [...]" unless
// x_min < x_max and y_min < y_max, all finite.
void checkDataRange(const char* what, double x_min, double x_max, double y_min, double y_max);

// The colour-bar look of the figures (dark outline and text, no panel).
ColourBarStyle barStyle(const FigureStyle& style);
// The tick count asked of niceStep for an axis `pixels` long.
int tickTarget(int pixels, const FigureStyle& style);
// The multiples of step inside [min, max] (empty if step <= 0 or min >= max).
std::vector<double> ticksWithStep(double min, double max, double step);
// The widest formatTick(v, step) of the ticks.
int maxLabelWidth(const Font& font, const std::vector<double>& ticks, double step, int px);

// The title's lines, then the subtitle's, wrapped at text_width pixels.
struct TitleLine {
  std::string text;
  int px;
  Rgba colour;
};
std::vector<TitleLine> titleLines(const Font& font, const FigureStyle& style,
                                  const std::string& title, const std::string& subtitle,
                                  int text_width);
// Image top to below the title block: margin, title and subtitle lines
// (wrapped at text_width) and the gap under them (the margin alone when both
// are empty).
int titleTextHeight(const Font& font, const FigureStyle& style, const std::string& title,
                    const std::string& subtitle, int text_width);
// Image top to the top of the frame: margin, title, subtitle, gap and frame.
int titleBlockHeight(const Font& font, const FigureStyle& style, const std::string& title,
                     const std::string& subtitle, int text_width);
// Plot bottom to the bottom of the x label row (or legend row), margin not
// included: frame, ticks, [tick labels], [x label / legend row].
int xAxisBlockHeight(const Font& font, const FigureStyle& style, bool tick_labels, bool label_row,
                     bool legend);
// Plot left edge to the left of the y label, margin not included: frame,
// ticks, the widest tick label, [the y label reading upwards].
int yAxisBlockWidth(const Font& font, const FigureStyle& style, int widest_tick_label,
                    const std::string& y_label);

// One major tick: its continuous pixel coordinate along the axis (column
// for x ticks, row for y ticks) and its label.
struct AxisTick {
  double pixel = 0;
  std::string label;
};

// Frame just outside `plot`, outward ticks (tick at lround(pixel)), their
// labels, the axis labels (y reading upwards) and the title and subtitle
// centred over the plot (cut with an ellipsis when too long). The layout
// these assume is the one of titleBlockHeight, xAxisBlockHeight and
// yAxisBlockWidth.
void drawFrameTicksAndLabels(Canvas& canvas, const Font& font, const FigureStyle& style,
                             const Rect& plot, const std::vector<AxisTick>& x_ticks,
                             const std::vector<AxisTick>& y_ticks, const std::string& x_label,
                             const std::string& y_label, const std::string& title,
                             const std::string& subtitle);

// ---------------------------------------------------------------- grids and legends

// The pixel columns [c0, c1) and rows [r0, r1) whose centres lie in the data
// cell [x0, x1] x [y0, y1].
inline Rect cellPixels(const PlotAxes& ax, double x0, double x1, double y0, double y1) {
  const int c0 = static_cast<int>(std::ceil(ax.pixelX(x0)));
  const int c1 = static_cast<int>(std::ceil(ax.pixelX(x1)));
  const int r0 = static_cast<int>(std::ceil(ax.pixelY(y1)));
  const int r1 = static_cast<int>(std::ceil(ax.pixelY(y0)));
  return {c0, r0, c1 - c0, r1 - r0};
}

// Labels (exact values) of every k-th tick so neighbouring labels do not
// touch: along x by their widths, along y (vertical) by the text height.
inline std::vector<std::string> thinnedLabels(const Font& font, const std::vector<double>& values,
                                              double spacing_px, int px, bool vertical) {
  std::vector<std::string> labels;
  int extent = vertical ? font.ascent(px) + font.descent(px) : 0;
  for (double v : values) {
    labels.push_back(exact(v));
    if (!vertical) extent = std::max(extent, font.width(labels.back(), px));
  }
  const int every =
      std::max(1, static_cast<int>(std::ceil((extent + 10) / std::max(1.0, spacing_px))));
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (i % every != 0) labels[i].clear();
  return labels;
}

inline constexpr int kLegendSymbolW = 46;  // legend symbol column
inline constexpr int kLegendTextGap = 9;

inline int legendRowHeight(const Font& font, const FigureStyle& st) {
  return font.ascent(st.tick_px) + font.descent(st.tick_px) + 9;
}

// The width of a legend with these texts (symbol column included).
inline int legendTextWidth(const Font& font, const FigureStyle& st,
                           const std::vector<std::string>& texts) {
  return kLegendSymbolW + kLegendTextGap + widestText(font, texts, st.tick_px);
}

// Legend rows top-down from (x, y): a symbol centred in the symbol column at
// centreY(), then text() writes the row's text and moves to the next row.
struct LegendCursor {
  const Font& font;
  const FigureStyle& st;
  int x, y;
  int row = 0;
  double centreY() const { return y + (row + 0.5) * legendRowHeight(font, st); }
  void text(Canvas& canvas, const std::string& s) { text(canvas, s, st.text); }
  void text(Canvas& canvas, const std::string& s, Rgba colour) {
    const int baseline = static_cast<int>(
        std::lround(centreY() + 0.5 * (font.ascent(st.tick_px) - font.descent(st.tick_px))));
    font.draw(canvas, x + kLegendSymbolW + kLegendTextGap, baseline, s, st.tick_px, colour);
    ++row;
  }
  double symbolX() const { return x + 0.5 * kLegendSymbolW; }
  // A w x h swatch centred on the symbol.
  Rect swatch(int w, int h) const {
    return {static_cast<int>(symbolX()) - w / 2, static_cast<int>(centreY()) - h / 2, w, h};
  }
  // A horizontal line symbol 2 x half_length long.
  void line(Canvas& canvas, double half_length, double width, Rgba colour) const {
    const double cx = symbolX(), cy = centreY();
    drawLine(canvas, cx - half_length, cy, cx + half_length, cy, width, colour);
  }
};

// A cross from (x0, y0) to (x1, y1) and from (x0, y1) to (x1, y0).
inline void drawX(Canvas& canvas, double x0, double y0, double x1, double y1, Rgba colour,
                  double width) {
  drawLine(canvas, x0, y0, x1, y1, width, colour);
  drawLine(canvas, x0, y1, x1, y0, width, colour);
}

}  // namespace panflow::figures::detail
