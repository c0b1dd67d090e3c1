#include "panflow/figures/run_figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "figure_internal.hpp"
#include "panflow/core/error.hpp"

namespace panflow::figures {

using namespace detail;

namespace {

const Rgba kInstant{150, 170, 200, 255};
const Rgba kPeriod{20, 70, 150, 255};
const Rgba kHeight{120, 80, 30, 255};
const Rgba kTransient{110, 110, 110, 255};

struct Panel {
  std::string y_label;
  const std::vector<double>* instant = nullptr;  // over measures.drive_time
  const std::vector<double>* period = nullptr;   // over measures.period_drive_time
  double scale = 1;                              // value shown = value * scale
};

std::vector<Panel> panelsOf(const RunMeasures& m) {
  std::vector<Panel> panels;
  panels.push_back({"\u03c9\u209c [rad/s]", &m.omega_t, &m.omega_t_period, 1});
  panels.push_back({"\u03c9\u1d63 [rad/s]", &m.omega_r, &m.omega_r_period, 1});
  if (!m.com_height.empty())
    panels.push_back({m.sigma > 0 ? "mean height / \u03c3" : "mean height [mm]", &m.com_height,
                      nullptr, m.sigma > 0 ? 1 / m.sigma : 1e3});
  return panels;
}

// The q-quantile of the finite values (NaN if none).
double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::pair<double, double> finiteSpan(const std::vector<double>& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  return {lo, hi};
}

std::pair<double, double> valueRange(const Panel& p) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (p.instant && !p.instant->empty()) {
    lo = std::min(lo, quantile(*p.instant, 0.05) * p.scale);
    hi = std::max(hi, quantile(*p.instant, 0.95) * p.scale);
  }
  if (p.period) {
    const auto [a, b] = finiteSpan(*p.period);
    if (a <= b) lo = std::min(lo, a * p.scale), hi = std::max(hi, b * p.scale);
  }
  if (!(lo <= hi)) return {NAN, NAN};
  if (p.period) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);  // the zero line shows
  return niceRange(lo, hi, 4);
}

// One path through the samples (a gap at non-finite values), thinned to the
// first, smallest, largest and last sample of each pixel column.
void drawSeries(Canvas& canvas, const PlotAxes& ax, const std::vector<double>& t,
                const std::vector<double>& v, double scale, double width, Rgba colour) {
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  setColour(cr, colour);
  cairo_set_line_width(cr, width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  bool pen_down = false;
  long column = std::numeric_limits<long>::min();
  std::size_t first = 0, low = 0, high = 0, last = 0;
  auto flush = [&] {
    if (column == std::numeric_limits<long>::min()) return;
    std::size_t order[4] = {first, low, high, last};
    std::sort(order, order + 4);
    for (std::size_t k = 0; k < 4; ++k) {
      if (k > 0 && order[k] == order[k - 1]) continue;
      const double x = ax.pixelX(t[order[k]]), y = ax.pixelY(v[order[k]] * scale);
      if (pen_down)
        cairo_line_to(cr, x, y);
      else
        cairo_move_to(cr, x, y), pen_down = true;
    }
  };
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(v[i])) {
      flush();
      column = std::numeric_limits<long>::min();
      pen_down = false;
      continue;
    }
    const long c = std::lround(std::floor(ax.pixelX(t[i])));
    if (c != column) {
      flush();
      column = c, first = low = high = last = i;
      continue;
    }
    last = i;
    if (v[i] < v[low]) low = i;
    if (v[i] > v[high]) high = i;
  }
  flush();
  cairo_stroke(cr);
  cairo_restore(cr);
}

void dashedVertical(Canvas& canvas, const PlotAxes& ax, double x, Rgba colour) {
  const double px = ax.pixelX(x);
  for (double y = ax.plot.y; y < ax.plot.bottom(); y += 10)
    drawLine(canvas, px, y, px, std::min<double>(y + 5, ax.plot.bottom()), 1.2, colour);
}

void dashedHorizontal(Canvas& canvas, const PlotAxes& ax, double y, Rgba colour) {
  const double py = ax.pixelY(y);
  for (double x = ax.plot.x; x < ax.plot.right(); x += 14)
    drawLine(canvas, x, py, std::min<double>(x + 7, ax.plot.right()), py, 1.2, colour);
}

}  // namespace

std::vector<PlotAxes> runMeasuresLayout(const RunMeasures& m, const RunFigureInfo& info,
                                        int* height) {
  if (m.omega_t.size() != m.drive_time.size() || m.omega_r.size() != m.drive_time.size() ||
      (!m.com_height.empty() && m.com_height.size() != m.drive_time.size()))
    throw Error("run measures figure: the per-snapshot series differ in length from the times");
  if (m.omega_t_period.size() != m.period_drive_time.size() ||
      m.omega_r_period.size() != m.period_drive_time.size())
    throw Error("run measures figure: the per-period series differ in length from the times");
  auto [t_lo, t_hi] = finiteSpan(m.drive_time);
  const auto [p_lo, p_hi] = finiteSpan(m.period_drive_time);
  t_lo = std::min(t_lo, p_lo), t_hi = std::max(t_hi, p_hi);
  if (!(t_lo < t_hi)) throw Error("run measures figure: no time span to draw");
  const Font& font = figureFont();
  const FigureStyle& st = info.style;
  const std::vector<Panel> panels = panelsOf(m);
  std::vector<std::string> legend{"instantaneous", "period-averaged", "averaging starts"};
  const int reserve = legendTextWidth(font, st, legend);

  std::vector<PlotLayoutOptions> options(panels.size());
  std::vector<std::pair<double, double>> ranges;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    PlotLayoutOptions& o = options[k];
    o.style = st;
    o.y_label = panels[k].y_label;
    o.right_reserve = reserve;
    o.show_x_tick_labels = k + 1 == panels.size();
    if (k == 0) o.title = info.title, o.subtitle = info.subtitle;
    if (k + 1 == panels.size()) o.x_label = "drive time [s]";
    auto r = valueRange(panels[k]);
    if (!std::isfinite(r.first)) r = {-1, 1};
    ranges.push_back(r);
  }
  std::vector<Rect> areas;
  int y = 0;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const int dec = PlotAxes::decoration({0, 0, info.width, 1000}, t_lo, t_hi, ranges[k].first,
                                         ranges[k].second, options[k])
                        .second;
    areas.push_back({0, y, info.width, dec + info.plot_height});
    y += areas.back().h;
  }
  if (height) *height = y;
  // Line the panels up: all get the largest left margin.
  int left = 0;
  for (std::size_t k = 0; k < panels.size(); ++k)
    left = std::max(
        left, PlotAxes::layout(areas[k], t_lo, t_hi, ranges[k].first, ranges[k].second, options[k])
                  .plot.x);
  std::vector<PlotAxes> axes;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    options[k].min_left = left;
    axes.push_back(
        PlotAxes::layout(areas[k], t_lo, t_hi, ranges[k].first, ranges[k].second, options[k]));
  }
  return axes;
}

Canvas runMeasuresFigure(const RunMeasures& m, const RunFigureInfo& info) {
  bool any = false;
  for (const auto* v :
       {&m.omega_t, &m.omega_r, &m.com_height, &m.omega_t_period, &m.omega_r_period})
    for (double x : *v) any = any || std::isfinite(x);
  if (!any) throw Error("run measures figure: no finite value to draw");
  int height = 0;
  const std::vector<PlotAxes> axes = runMeasuresLayout(m, info, &height);
  const std::vector<Panel> panels = panelsOf(m);
  const FigureStyle& st = info.style;
  const Font& font = figureFont();
  Canvas canvas(info.width, height);
  clearFigure(canvas, st);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const PlotAxes& ax = axes[k];
    const Panel& p = panels[k];
    ClipTo clip(canvas, ax.plot);
    if (p.period) dashedHorizontal(canvas, ax, 0, Rgba{190, 190, 190, 255});
    if (std::isfinite(m.transient)) dashedVertical(canvas, ax, m.transient, kTransient);
    drawSeries(canvas, ax, m.drive_time, *p.instant, p.scale, 1.0, p.period ? kInstant : kHeight);
    if (p.period) {
      drawSeries(canvas, ax, m.period_drive_time, *p.period, p.scale, 2.2, kPeriod);
      if (m.period_drive_time.size() <= 400)
        for (std::size_t i = 0; i < m.period_drive_time.size(); ++i)
          if (std::isfinite((*p.period)[i]))
            fillDisc(canvas, ax.pixelX(m.period_drive_time[i]), ax.pixelY((*p.period)[i] * p.scale),
                     2.6, kPeriod);
    }
  }
  for (const PlotAxes& ax : axes) drawPlotAxes(canvas, ax);
  LegendCursor lc{font, st, axes[0].reserved.x, axes[0].plot.y};
  lc.line(canvas, 15, 1.5, kInstant);
  lc.text(canvas, "instantaneous");
  lc.line(canvas, 15, 2.2, kPeriod);
  fillDisc(canvas, lc.symbolX(), lc.centreY(), 2.6, kPeriod);
  lc.text(canvas, "period-averaged");
  if (std::isfinite(m.transient)) {
    const double cx = lc.symbolX(), cy = lc.centreY();
    for (double yy = cy - 9; yy < cy + 9; yy += 6)
      drawLine(canvas, cx, yy, cx, yy + 3, 1.2, kTransient);
    lc.text(canvas, "averaging starts");
  }
  return canvas;
}

}  // namespace panflow::figures
