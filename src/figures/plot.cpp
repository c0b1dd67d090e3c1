// Plots with independent x and y scales (see plot.hpp), laid out and framed
// with the same pieces as figure.cpp's Axes.
#include "panflow/figures/plot.hpp"

#include <algorithm>
#include <cmath>

#include "figure_internal.hpp"
#include "panflow/core/error.hpp"

namespace panflow::figures {

using namespace detail;

namespace {

double smallestGap(const std::vector<double>& values) {
  double gap = 0;
  for (std::size_t i = 1; i < values.size(); ++i) {
    const double d = std::abs(values[i] - values[i - 1]);
    if (d > 0 && (!(gap > 0) || d < gap)) gap = d;
  }
  return gap;
}

// The step of an axis `pixels` long: fixed, or about one tick per
// tick_spacing_px.
double autoStep(double min, double max, double fixed, int pixels, const FigureStyle& st) {
  return fixed > 0 ? fixed : niceStep(min, max, tickTarget(pixels, st));
}

std::vector<double> ticksOf(const std::vector<double>& explicit_values, double min, double max,
                            double step) {
  if (!explicit_values.empty()) return explicit_values;
  return ticksWithStep(min, max, step);
}

std::vector<std::string> labelsOf(const std::vector<double>& ticks,
                                  const std::vector<double>& explicit_values,
                                  const std::vector<std::string>& explicit_labels, double step) {
  std::vector<std::string> out;
  if (!explicit_values.empty()) {
    if (!explicit_labels.empty()) return explicit_labels;
    for (double v : ticks) out.push_back(exact(v));
    return out;
  }
  for (double v : ticks) out.push_back(formatTick(v, step));
  return out;
}

Margins plotMargins(const Font& font, const PlotLayoutOptions& o, double x_min, double x_max,
                    double y_min, double y_max, int plot_w, int plot_h, int width) {
  const FigureStyle& st = o.style;
  const int f = st.frame_px;
  Margins m;
  m.top = titleBlockHeight(font, st, o.title, o.subtitle, width - 2 * st.margin);
  // An x label sits below the tick-label row even when the labels are off.
  const bool tick_row = o.show_x_tick_labels || !o.x_label.empty();
  m.bottom = xAxisBlockHeight(font, st, tick_row, !o.x_label.empty(), false) + st.margin;
  const double ystep = autoStep(y_min, y_max, o.y_tick_step, plot_h, st);
  const std::vector<double> yt = ticksOf(o.y_tick_values, y_min, y_max, ystep);
  const int y_label_w =
      widestText(font, labelsOf(yt, o.y_tick_values, o.y_tick_labels, ystep), st.tick_px);
  m.left = std::max(o.min_left, st.margin + yAxisBlockWidth(font, st, y_label_w, o.y_label));
  // Room for half the last x tick label beyond the frame.
  const double xstep = autoStep(x_min, x_max, o.x_tick_step, plot_w, st);
  const std::vector<double> xt = ticksOf(o.x_tick_values, x_min, x_max, xstep);
  int half_label = 0;
  if (o.show_x_tick_labels && !xt.empty()) {
    const std::vector<std::string> xl = labelsOf(xt, o.x_tick_values, o.x_tick_labels, xstep);
    half_label = font.width(xl.back(), st.tick_px) / 2 + 2;
  }
  m.right = st.margin + std::max(f, half_label);
  if (o.right_reserve > 0) m.right = st.margin + f + kBarGap + o.right_reserve;
  return m;
}

void checkLabels(const std::vector<double>& values, const std::vector<std::string>& labels,
                 const char* axis) {
  if (!labels.empty() && labels.size() != values.size())
    throw Error(std::string("plot axes: ") + std::to_string(labels.size()) + " " + axis +
                " tick labels for " + std::to_string(values.size()) + " tick values");
}

// The margins after two passes (they depend on the ticks, which depend on
// the plot size when the step is automatic).
Margins settledMargins(const Font& font, const Rect& area, double x_min, double x_max, double y_min,
                       double y_max, const PlotLayoutOptions& o) {
  int pw = std::max(16, area.w - 200), ph = std::max(16, area.h - 200);
  Margins m;
  for (int pass = 0; pass < 2; ++pass) {
    m = plotMargins(font, o, x_min, x_max, y_min, y_max, pw, ph, area.w);
    pw = area.w - m.left - m.right, ph = area.h - m.top - m.bottom;
  }
  return m;
}

}  // namespace

PlotAxes PlotAxes::layout(const Rect& area, double x_min, double x_max, double y_min, double y_max,
                          const PlotLayoutOptions& o) {
  checkDataRange("plot axes", x_min, x_max, y_min, y_max);
  checkLabels(o.x_tick_values, o.x_tick_labels, "x");
  checkLabels(o.y_tick_values, o.y_tick_labels, "y");
  const Font& font = o.font ? *o.font : figureFont();
  const Margins m = settledMargins(font, area, x_min, x_max, y_min, y_max, o);
  const int pw = area.w - m.left - m.right, ph = area.h - m.top - m.bottom;
  if (pw < 16 || ph < 16)
    throw Error("plot axes: " + std::to_string(area.w) + " x " + std::to_string(area.h) +
                " pixels leave no room for the plot");
  PlotAxes a;
  a.x_min = x_min, a.x_max = x_max, a.y_min = y_min, a.y_max = y_max;
  a.plot = {area.x + m.left, area.y + m.top, pw, ph};
  a.x_scale = pw / (x_max - x_min);
  a.y_scale = ph / (y_max - y_min);
  a.title = o.title, a.subtitle = o.subtitle, a.x_label = o.x_label, a.y_label = o.y_label;
  a.x_tick_step = o.x_tick_step, a.y_tick_step = o.y_tick_step;
  a.x_tick_values = o.x_tick_values, a.y_tick_values = o.y_tick_values;
  a.x_tick_labels = o.x_tick_labels, a.y_tick_labels = o.y_tick_labels;
  a.show_x_tick_labels = o.show_x_tick_labels;
  if (o.right_reserve > 0)
    a.reserved = {a.plot.right() + o.style.frame_px + kBarGap, a.plot.y, o.right_reserve, a.plot.h};
  a.style = o.style;
  a.font = o.font;
  return a;
}

std::pair<int, int> PlotAxes::decoration(const Rect& area, double x_min, double x_max, double y_min,
                                         double y_max, const PlotLayoutOptions& o) {
  checkDataRange("plot axes", x_min, x_max, y_min, y_max);
  const Font& font = o.font ? *o.font : figureFont();
  const Margins m = settledMargins(font, area, x_min, x_max, y_min, y_max, o);
  return {m.left + m.right, m.top + m.bottom};
}

double PlotAxes::xTickStep() const {
  if (!x_tick_values.empty()) return smallestGap(x_tick_values);
  return autoStep(x_min, x_max, x_tick_step, plot.w, style);
}
double PlotAxes::yTickStep() const {
  if (!y_tick_values.empty()) return smallestGap(y_tick_values);
  return autoStep(y_min, y_max, y_tick_step, plot.h, style);
}
std::vector<double> PlotAxes::xTicks() const {
  return ticksOf(x_tick_values, x_min, x_max, xTickStep());
}
std::vector<double> PlotAxes::yTicks() const {
  return ticksOf(y_tick_values, y_min, y_max, yTickStep());
}
std::vector<std::string> PlotAxes::xTickLabels() const {
  return labelsOf(xTicks(), x_tick_values, x_tick_labels, xTickStep());
}
std::vector<std::string> PlotAxes::yTickLabels() const {
  return labelsOf(yTicks(), y_tick_values, y_tick_labels, yTickStep());
}

void drawPlotAxes(Canvas& canvas, const PlotAxes& a) {
  std::vector<AxisTick> xt, yt;
  const std::vector<double> xv = a.xTicks(), yv = a.yTicks();
  const std::vector<std::string> xl = a.xTickLabels(), yl = a.yTickLabels();
  for (std::size_t i = 0; i < xv.size(); ++i)
    xt.push_back({a.pixelX(xv[i]), a.show_x_tick_labels ? xl[i] : std::string()});
  for (std::size_t i = 0; i < yv.size(); ++i) yt.push_back({a.pixelY(yv[i]), yl[i]});
  drawFrameTicksAndLabels(canvas, a.textFont(), a.style, a.plot, xt, yt, a.x_label, a.y_label,
                          a.title, a.subtitle);
}

std::pair<double, double> niceRange(double lo, double hi, int target, double pad) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {0, 1};
  if (lo > hi) std::swap(lo, hi);
  if (!(hi > lo)) {
    const double half = lo == 0 ? 1 : 0.5 * std::abs(lo);
    lo -= half, hi += half;
  }
  const double w = hi - lo;
  lo -= pad * w, hi += pad * w;
  const double step = niceStep(lo, hi, target);
  if (!(step > 0)) return {lo, hi};
  return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step};
}

}  // namespace panflow::figures
