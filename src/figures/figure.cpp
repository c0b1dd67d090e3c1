// Paper figures of the M5 fields on the CPU (see figure.hpp).
#include "panflow/figures/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <utility>

#include "figure_internal.hpp"
#include "panflow/analysis/colour_maps.hpp"
#include "panflow/core/error.hpp"
#include "panflow/core/types.hpp"

namespace panflow::figures {

const Font& figureFont() {
  static const Font font(defaultFontPath());
  return font;
}

// ---------------------------------------------------------------- shared helpers

namespace detail {

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string trueMinus(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool sign =
        s[i] == '-' && (i == 0 || s[i - 1] == 'e' || s[i - 1] == ' ' || s[i - 1] == '(');
    if (sign)
      out += "\u2212";
    else
      out += s[i];
  }
  return out;
}

Rect drawTextUp(Canvas* canvas, const Font& font, int x, int y_centre, const std::string& text,
                int px, Rgba colour) {
  const TextBounds lb = font.bounds(text, px);
  if (lb.empty()) return {};
  const int tw = lb.right - lb.left, th = lb.bottom - lb.top;
  const int y0 = y_centre - tw / 2;
  // Ink box {x, y0, th, tw}: the baseline -lb.top right of x, the pen at the
  // bottom of the run.
  if (canvas) font.drawUp(*canvas, x - lb.top, y0 + tw + lb.left, text, px, colour);
  return {x, y0, th, tw};
}

void fillTriangle(Canvas& canvas, double ax, double ay, double bx, double by, double cx, double cy,
                  Rgba colour) {
  if (!std::isfinite(ax + ay + bx + by + cx + cy)) return;
  cairo_t* cr = canvas.cairo();
  cairo_new_path(cr);
  cairo_move_to(cr, ax, ay);
  cairo_line_to(cr, bx, by);
  cairo_line_to(cr, cx, cy);
  cairo_close_path(cr);
  setColour(cr, colour);
  cairo_fill(cr);
}

void strokeRing(Canvas& canvas, double cx, double cy, double r, double width_px, Rgba colour) {
  if (!(r > 0) || !(width_px > 0)) return;
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  cairo_new_path(cr);
  cairo_arc(cr, cx, cy, r, 0, 2 * kPi);
  cairo_set_line_width(cr, width_px);
  setColour(cr, colour);
  cairo_stroke(cr);
  cairo_restore(cr);
}

ColourBarStyle barStyle(const FigureStyle& st) {
  ColourBarStyle cb;
  cb.font_px = st.tick_px;
  cb.text = st.text;
  cb.outline = st.frame;
  cb.draw_panel = false;
  cb.padding = 0;
  cb.tick_length = 6;
  cb.label_along_bar = true;
  return cb;
}

int tickTarget(int pixels, const FigureStyle& st) {
  return std::max(
      3, static_cast<int>(std::lround(double(pixels) / std::max(20, st.tick_spacing_px))) + 1);
}

std::vector<double> ticksWithStep(double min, double max, double step) {
  std::vector<double> t;
  if (!(step > 0) || !(min < max)) return t;
  const double eps = 1e-9;
  const long long k0 = static_cast<long long>(std::ceil(min / step - eps));
  const long long k1 = static_cast<long long>(std::floor(max / step + eps));
  for (long long k = k0; k <= k1 && t.size() < 1000; ++k) t.push_back(k == 0 ? 0.0 : k * step);
  return t;
}

int maxLabelWidth(const Font& font, const std::vector<double>& ticks, double step, int px) {
  int w = 0;
  for (double v : ticks) w = std::max(w, font.width(formatTick(v, step), px));
  return w;
}

void checkDataRange(const char* what, double x_min, double x_max, double y_min, double y_max) {
  if (!(x_min < x_max) || !(y_min < y_max) || !std::isfinite(x_min) || !std::isfinite(x_max) ||
      !std::isfinite(y_min) || !std::isfinite(y_max))
    throw Error(std::string(what) + ": empty or non-finite data range [" + format("%g", x_min) +
                ", " + format("%g", x_max) + "] x [" + format("%g", y_min) + ", " +
                format("%g", y_max) + "]");
}

std::vector<TitleLine> titleLines(const Font& font, const FigureStyle& st, const std::string& title,
                                  const std::string& subtitle, int text_width) {
  std::vector<TitleLine> lines;
  for (const std::string& l : wrapText(font, title, st.title_px, text_width))
    lines.push_back({l, st.title_px, st.text});
  for (const std::string& l : wrapText(font, subtitle, st.subtitle_px, text_width))
    lines.push_back({l, st.subtitle_px, st.subtitle_text});
  return lines;
}

int titleTextHeight(const Font& font, const FigureStyle& st, const std::string& title,
                    const std::string& subtitle, int text_width) {
  int h = st.margin;
  const std::vector<TitleLine> lines = titleLines(font, st, title, subtitle, text_width);
  for (std::size_t i = 0; i < lines.size(); ++i)
    h += (i > 0 ? kLineGap : 0) + font.ascent(lines[i].px) + font.descent(lines[i].px);
  if (!lines.empty()) h += kTitleGap;
  return h;
}

int titleBlockHeight(const Font& font, const FigureStyle& st, const std::string& title,
                     const std::string& subtitle, int text_width) {
  // No title block: the frame a little below the margin.
  return titleTextHeight(font, st, title, subtitle, text_width) + st.frame_px +
         (title.empty() && subtitle.empty() ? 4 : 0);
}

int xAxisBlockHeight(const Font& font, const FigureStyle& st, bool tick_labels, bool label_row,
                     bool legend) {
  int h = st.frame_px + st.tick_length;
  if (tick_labels) h += kTickLabelGap + font.ascent(st.tick_px) + font.descent(st.tick_px);
  if (label_row || legend)
    h += kLabelGap + font.ascent(st.label_px) + font.descent(st.label_px) + (legend ? 6 : 0);
  return h;
}

int yAxisBlockWidth(const Font& font, const FigureStyle& st, int widest_tick_label,
                    const std::string& y_label) {
  int w = st.frame_px + st.tick_length + kTickLabelGap + widest_tick_label;
  if (!y_label.empty()) {
    const TextBounds b = font.bounds(y_label, st.label_px);
    w += kLabelGap + (b.empty() ? 0 : b.bottom - b.top);
  }
  return w;
}

void drawFrameTicksAndLabels(Canvas& canvas, const Font& font, const FigureStyle& st, const Rect& p,
                             const std::vector<AxisTick>& x_ticks,
                             const std::vector<AxisTick>& y_ticks, const std::string& x_label,
                             const std::string& y_label, const std::string& title,
                             const std::string& subtitle) {
  const int f = st.frame_px;
  strokeRect(canvas, {p.x - f, p.y - f, p.w + 2 * f, p.h + 2 * f}, f, st.frame);

  const TextBounds digits = font.bounds("0123456789", st.tick_px);
  const int digit_h = digits.empty() ? st.tick_px * 3 / 4 : -digits.top;
  const int tw = std::max(1, f);
  // x ticks.
  const int x_label_baseline =
      p.bottom() + f + st.tick_length + kTickLabelGap + font.ascent(st.tick_px);
  for (const AxisTick& t : x_ticks) {
    const int c = static_cast<int>(std::lround(t.pixel));
    fillRect(canvas, {c - tw / 2, p.bottom() + f, tw, st.tick_length}, st.frame);
    font.draw(canvas, c - font.width(t.label, st.tick_px) / 2, x_label_baseline, t.label,
              st.tick_px, st.text);
  }
  // y ticks.
  int widest = 0;
  for (const AxisTick& t : y_ticks) {
    const int r = static_cast<int>(std::lround(t.pixel));
    fillRect(canvas, {p.x - f - st.tick_length, r - tw / 2, st.tick_length, tw}, st.frame);
    const int w = font.width(t.label, st.tick_px);
    widest = std::max(widest, w);
    font.draw(canvas, p.x - f - st.tick_length - kTickLabelGap - w, r + (digit_h + 1) / 2, t.label,
              st.tick_px, st.text);
  }
  // Axis labels.
  if (!x_label.empty()) {
    const int baseline =
        x_label_baseline + font.descent(st.tick_px) + kLabelGap + font.ascent(st.label_px);
    const int w = font.width(x_label, st.label_px);
    font.draw(canvas, p.x + (p.w - w) / 2, baseline, x_label, st.label_px, st.text);
  }
  if (!y_label.empty()) {
    const TextBounds b = font.bounds(y_label, st.label_px);
    const int th = b.empty() ? 0 : b.bottom - b.top;
    const int x = p.x - f - st.tick_length - kTickLabelGap - widest - kLabelGap - th;
    drawTextUp(&canvas, font, x, p.y + p.h / 2, y_label, st.label_px, st.text);
  }
  // Title block, centred over the plot but kept inside the canvas; lines
  // too long wrap (the layout reserved their height), from the frame up.
  int cursor = p.y - f - kTitleGap;
  const std::vector<TitleLine> lines =
      titleLines(font, st, title, subtitle, canvas.width() - 2 * st.margin);
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    const int w = font.width(it->text, it->px);
    int x = p.x + (p.w - w) / 2;
    x = std::clamp(x, st.margin, std::max(st.margin, canvas.width() - st.margin - w));
    font.draw(canvas, x, cursor - font.descent(it->px), it->text, it->px, it->colour);
    cursor -= font.ascent(it->px) + font.descent(it->px) + kLineGap;
  }
}

}  // namespace detail

using namespace detail;

namespace {

constexpr double kTwoPi = 2 * kPi;

// ---------------------------------------------------------------- layout

// One step for both axes (equal aspect: the same pixel spacing), from the
// axis with the larger pixel extent; an axis that would get fewer than two
// ticks with it takes its own.
double commonStep(double xr_min, double xr_max, double yr_min, double yr_max, int w_px, int h_px,
                  const FigureStyle& st) {
  if (w_px >= h_px) return niceStep(xr_min, xr_max, tickTarget(w_px, st));
  return niceStep(yr_min, yr_max, tickTarget(h_px, st));
}

double axisStep(double min, double max, double common, int px, const FigureStyle& st) {
  if (ticksWithStep(min, max, common).size() >= 2) return common;
  return niceStep(min, max, std::max(3, tickTarget(px, st)));
}

Margins margins(const Font& font, const AxesLayoutOptions& o, double x_min, double x_max,
                double y_min, double y_max, int plot_w, int plot_h, int width) {
  const FigureStyle& st = o.style;
  Margins m;
  const int f = st.frame_px;
  m.top = titleBlockHeight(font, st, o.title, o.subtitle, width - 2 * st.margin);
  m.bottom = xAxisBlockHeight(font, st, true, !o.x_label.empty(), o.legend) + st.margin;
  const double common = commonStep(x_min, x_max, y_min, y_max, plot_w, plot_h, st);
  const double ystep = axisStep(y_min, y_max, common, plot_h, st);
  const double xstep = axisStep(x_min, x_max, common, plot_w, st);
  m.left = st.margin +
           yAxisBlockWidth(
               font, st, maxLabelWidth(font, ticksWithStep(y_min, y_max, ystep), ystep, st.tick_px),
               o.y_label);
  // Right: colour bar, or room for the last x tick label.
  const std::vector<double> xt = ticksWithStep(x_min, x_max, xstep);
  const int half_label =
      xt.empty() ? 0 : font.width(formatTick(xt.back(), xstep), st.tick_px) / 2 + 2;
  m.right = st.margin + std::max(f, half_label);
  if (o.colour_bar) {
    const Rect bar{0, 0, kBarWidth, std::max(100, plot_h)};
    const Rect foot =
        colourBarFootprint(font, bar, o.colour_min, o.colour_max, o.colour_label, 6, barStyle(st));
    m.right = st.margin + f + kBarGap + (foot.right() - bar.x);
  }
  return m;
}

}  // namespace

// ---------------------------------------------------------------- Axes

Axes Axes::layout(const Rect& area, double x_min, double x_max, double y_min, double y_max,
                  double unit, const AxesLayoutOptions& o) {
  checkDataRange("figure axes", x_min, x_max, y_min, y_max);
  if (!(unit > 0) || !std::isfinite(unit))
    throw Error("figure axes: unit must be > 0, not " + format("%g", unit));
  const Font& font = o.font ? *o.font : figureFont();
  const double xr = x_max - x_min, yr = y_max - y_min;
  // Margins depend on the ticks, which depend on the plot size: two passes.
  int pw = std::max(16, area.w - 200), ph = std::max(16, area.h - 200);
  Margins m;
  double s = 1;
  for (int pass = 0; pass < 2; ++pass) {
    m = margins(font, o, x_min, x_max, y_min, y_max, pw, ph, area.w);
    const int aw = area.w - m.left - m.right, ah = area.h - m.top - m.bottom;
    s = std::min(aw / xr, ah / yr);
    pw = static_cast<int>(std::floor(s * xr + 1e-9));
    ph = static_cast<int>(std::floor(s * yr + 1e-9));
  }
  if (pw < 16 || ph < 16)
    throw Error("figure axes: " + std::to_string(area.w) + " x " + std::to_string(area.h) +
                " pixels leave no room for the plot");
  const int aw = area.w - m.left - m.right, ah = area.h - m.top - m.bottom;
  Axes a;
  a.x_min = x_min, a.x_max = x_max, a.y_min = y_min, a.y_max = y_max;
  a.unit = unit;
  a.scale = s;
  a.plot = {area.x + m.left + (aw - pw) / 2, area.y + m.top + (ah - ph) / 2, pw, ph};
  a.title = o.title, a.subtitle = o.subtitle, a.x_label = o.x_label, a.y_label = o.y_label;
  a.style = o.style;
  a.font = o.font;
  if (o.colour_bar) {
    a.colour_bar = {a.plot.right() + o.style.frame_px + kBarGap, a.plot.y, kBarWidth, a.plot.h};
    a.colour_min = o.colour_min, a.colour_max = o.colour_max, a.colour_label = o.colour_label;
  }
  if (o.legend) {
    const FigureStyle& st = o.style;
    a.legend_baseline = a.plot.bottom() + st.frame_px + st.tick_length + kTickLabelGap +
                        font.ascent(st.tick_px) + font.descent(st.tick_px) + kLabelGap +
                        font.ascent(st.label_px) + 3;
  }
  return a;
}

int Axes::fittedHeight(int width, double x_min, double x_max, double y_min, double y_max,
                       const AxesLayoutOptions& o) {
  if (!(x_min < x_max) || !(y_min < y_max)) throw Error("figure axes: empty data range");
  const Font& font = o.font ? *o.font : figureFont();
  const double ratio = (y_max - y_min) / (x_max - x_min);
  int pw = std::max(16, width - 200), ph = std::max(16, static_cast<int>(pw * ratio));
  int height = 0;
  for (int pass = 0; pass < 3; ++pass) {
    const Margins m = margins(font, o, x_min, x_max, y_min, y_max, pw, ph, width);
    pw = std::max(16, width - m.left - m.right);
    ph = static_cast<int>(std::ceil(pw * ratio));
    height = m.top + m.bottom + ph;
  }
  return height;
}

double Axes::xTickStep() const {
  const double common = commonStep(x_min, x_max, y_min, y_max, plot.w, plot.h, style);
  return axisStep(x_min, x_max, common, plot.w, style);
}
double Axes::yTickStep() const {
  const double common = commonStep(x_min, x_max, y_min, y_max, plot.w, plot.h, style);
  return axisStep(y_min, y_max, common, plot.h, style);
}
std::vector<double> Axes::xTicks() const {
  return ticksWithStep(x_min, x_max, xTickStep());
}
std::vector<double> Axes::yTicks() const {
  return ticksWithStep(y_min, y_max, yTickStep());
}

void clearFigure(Canvas& canvas, const FigureStyle& style) {
  fillRect(canvas, {0, 0, canvas.width(), canvas.height()}, style.background);
}

void drawAxes(Canvas& canvas, const Axes& a) {
  std::vector<AxisTick> xt, yt;
  const double xs = a.xTickStep(), ys = a.yTickStep();
  for (double v : a.xTicks()) xt.push_back({a.pixelX(v), formatTick(v, xs)});
  for (double v : a.yTicks()) yt.push_back({a.pixelY(v), formatTick(v, ys)});
  drawFrameTicksAndLabels(canvas, a.textFont(), a.style, a.plot, xt, yt, a.x_label, a.y_label,
                          a.title, a.subtitle);
}

Rect drawFigureColourBar(Canvas& canvas, const Axes& axes, const std::string& map, double min,
                         double max, const std::string& label) {
  if (axes.colour_bar.empty()) return {};
  return drawColourBar(canvas, axes.textFont(), axes.colour_bar, map, min, max, label, 6,
                       barStyle(axes.style));
}

// ---------------------------------------------------------------- arrows

void drawArrow(Canvas& canvas, double x0, double y0, double x1, double y1, double shaft_px,
               double head_length_px, double head_width_px, Rgba colour) {
  const double dx = x1 - x0, dy = y1 - y0, len = std::hypot(dx, dy);
  if (!std::isfinite(len)) return;
  if (len < 1e-9) {
    fillDisc(canvas, x1, y1, std::max(shaft_px, 1.0) * 0.75, colour);
    return;
  }
  const double ux = dx / len, uy = dy / len;
  const double hl = std::min(head_length_px, len);
  const double hw = head_width_px / 2;
  // Shaft up to just inside the head's base (the head covers the join).
  const double shaft_end = len - hl * 0.6;
  if (shaft_end > 0)
    drawLine(canvas, x0, y0, x0 + ux * shaft_end, y0 + uy * shaft_end, shaft_px, colour);
  const double bx = x1 - ux * hl, by = y1 - uy * hl;
  fillTriangle(canvas, x1, y1, bx - uy * hw, by + ux * hw, bx + uy * hw, by - ux * hw, colour);
}

namespace {

struct ArrowCell {
  double cx, cy;  // pixels
  double u, v, mag;
};

std::int64_t effectiveMinCount(const analysis::VectorField& field, const ArrowStyle& style) {
  std::int64_t min_count = std::max<std::int64_t>(1, style.min_count);
  if (style.min_count_fraction > 0) {
    std::vector<std::int64_t> counts;
    for (std::int64_t c : field.count)
      if (c > 0) counts.push_back(c);
    if (!counts.empty()) {
      const std::size_t mid = counts.size() / 2;
      std::nth_element(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(mid),
                       counts.end());
      min_count = std::max(
          min_count,
          static_cast<std::int64_t>(std::ceil(style.min_count_fraction * counts[mid] - 1e-9)));
    }
  }
  return min_count;
}

std::vector<ArrowCell> arrowCells(const Axes& axes, const analysis::VectorField& field,
                                  const ArrowStyle& style) {
  std::vector<ArrowCell> cells;
  const analysis::FieldGrid& g = field.grid;
  if (field.u.size() < g.size() || field.v.size() < g.size()) return cells;
  const std::int64_t min_count = effectiveMinCount(field, style);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
      const std::int64_t count = k < field.count.size() ? field.count[k] : 0;
      if (count < min_count) continue;
      const double u = field.u[k], v = field.v[k];
      if (!std::isfinite(u) || !std::isfinite(v)) continue;
      cells.push_back(
          {axes.fieldPixelX(g.centreX(i)), axes.fieldPixelY(g.centreY(j)), u, v, std::hypot(u, v)});
    }
  return cells;
}

// The value among 1, 2, 2.5, 5 times a power of ten nearest to v (v > 0) in
// ratio.
double niceNearest(double v) {
  const double mag = std::pow(10.0, std::floor(std::log10(v)));
  double best = mag, best_err = 1e300;
  for (double n : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    const double err = std::abs(std::log(n * mag / v));
    if (err < best_err) best = n * mag, best_err = err;
  }
  return best;
}

double percentile95(std::vector<double> m) {
  if (m.empty()) return 0;
  const std::size_t k =
      std::min(m.size() - 1, static_cast<std::size_t>(std::floor(0.95 * (m.size() - 1) + 0.5)));
  std::nth_element(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(k), m.end());
  return m[k];
}

double cellPixels(const Axes& axes, const analysis::FieldGrid& g) {
  return std::min(std::abs(g.dx), std::abs(g.dy)) / axes.unit * axes.scale;
}

// Moves the arrow of length len [px] centred at (cx, cy) along its direction
// (ux, uy) into the disc of style.clip_radius about the origin, less its
// shaft's and head's half widths, shortening it to the chord only if it is
// longer. False if its line misses the disc.
bool fitInDisc(const Axes& axes, const ArrowStyle& style, double shaft, double max_head, double ux,
               double uy, double& cx, double& cy, double& len) {
  const double head_half = 0.5 * std::min(style.head_length * len, max_head) * style.head_width;
  const double rd = style.clip_radius * axes.scale - 1 - 0.5 * std::max(shaft, 2 * head_half);
  if (!(rd > 0)) return false;
  const double px = cx - axes.pixelX(0), py = cy - axes.pixelY(0);
  // |p + t u| = rd for t in {t_lo, t_hi}.
  const double b = px * ux + py * uy, d = b * b - (px * px + py * py - rd * rd);
  if (!(d > 0)) return false;
  const double t_lo = -b - std::sqrt(d), t_hi = -b + std::sqrt(d);
  len = std::min(len, t_hi - t_lo);
  const double t = std::clamp(0.0, t_lo + 0.5 * len, t_hi - 0.5 * len);
  cx += t * ux, cy += t * uy;
  return true;
}

}  // namespace

ArrowFieldResult arrowFieldScale(const Axes& axes, const analysis::VectorField& field,
                                 const ArrowStyle& style) {
  ArrowFieldResult r;
  r.min_count = effectiveMinCount(field, style);
  const std::vector<ArrowCell> cells = arrowCells(axes, field, style);
  std::vector<double> mags;
  double max_mag = 0;
  for (const ArrowCell& c : cells) mags.push_back(c.mag), max_mag = std::max(max_mag, c.mag);
  const double p95 = percentile95(mags);
  const double typical = p95 > 0 ? p95 : max_mag;
  if (style.length == ArrowLength::Magnitude) {
    if (style.pixels_per_value > 0)
      r.pixels_per_value = style.pixels_per_value;
    else if (typical > 0)
      r.pixels_per_value = style.typical_cells * cellPixels(axes, field.grid) / typical;
    else
      r.pixels_per_value = 0;
    if (style.legend)
      r.legend_value = style.legend_value > 0 ? style.legend_value
                       : typical > 0          ? niceNearest(typical)
                                              : 0;
  }
  if (style.colour_min < style.colour_max) {
    r.colour_min = style.colour_min, r.colour_max = style.colour_max;
  } else {
    r.colour_min = 0, r.colour_max = max_mag > 0 ? max_mag : 1;
  }
  return r;
}

ArrowFieldResult drawArrowField(Canvas& canvas, const Axes& axes,
                                const analysis::VectorField& field, const ArrowStyle& style) {
  if (style.by_magnitude) analysis::colourMap(style.map, 0);  // InputError before drawing
  ArrowFieldResult r = arrowFieldScale(axes, field, style);
  const std::vector<ArrowCell> cells = arrowCells(axes, field, style);
  const double cell_px = cellPixels(axes, field.grid);
  const double shaft = style.shaft_px > 0 ? style.shaft_px : std::max(1.3, cell_px / 18);
  const double max_head = style.max_head_cells * cell_px;
  auto colourOf = [&](double mag) {
    if (!style.by_magnitude) return style.colour;
    return analysis::colourMap(style.map, (mag - r.colour_min) / (r.colour_max - r.colour_min));
  };
  {
    ClipTo clip(canvas, axes.plot);
    for (const ArrowCell& c : cells) {
      double len;
      if (style.length == ArrowLength::Fixed)
        len = style.fixed_cells * cell_px;
      else
        len = c.mag * r.pixels_per_value;
      if (!std::isfinite(len)) continue;
      // Pixel direction (y down).
      const double ux = c.mag > 0 ? c.u / c.mag : 0, uy = c.mag > 0 ? -c.v / c.mag : 0;
      double cx = c.cx, cy = c.cy;
      if (style.clip_radius > 0 && !fitInDisc(axes, style, shaft, max_head, ux, uy, cx, cy, len))
        continue;
      const double hl = std::min(style.head_length * len, max_head);
      drawArrow(canvas, cx - 0.5 * len * ux, cy - 0.5 * len * uy, cx + 0.5 * len * ux,
                cy + 0.5 * len * uy, shaft, hl, hl * style.head_width, colourOf(c.mag));
      ++r.arrows;
    }
  }
  if (style.by_magnitude && style.colour_bar && !axes.colour_bar.empty())
    r.colour_bar = drawFigureColourBar(canvas, axes, style.map, r.colour_min, r.colour_max,
                                       style.colour_label);
  if (style.length == ArrowLength::Magnitude && style.legend && r.legend_value > 0 &&
      axes.legend_baseline >= 0 && r.pixels_per_value > 0) {
    const Font& font = axes.textFont();
    const int px = axes.style.label_px;
    const std::string text = trueMinus(format("%g", r.legend_value)) + " " + style.unit;
    const int tw = font.width(text, px);
    const double len = r.legend_value * r.pixels_per_value;
    const int right = axes.plot.right();
    const int text_x = right - tw;
    const double y = axes.legend_baseline - font.ascent(px) * 0.36;
    const double x1 = text_x - 10, x0 = x1 - len;
    const double hl = std::min(style.head_length * len, max_head);
    drawArrow(canvas, x0, y, x1, y, shaft, hl, hl * style.head_width, axes.style.text);
    font.draw(canvas, text_x, axes.legend_baseline, text, px, axes.style.text);
    const TextBounds tb = font.bounds(text, px);
    r.legend = unite(Rect{static_cast<int>(std::floor(x0)), static_cast<int>(y - hl),
                          static_cast<int>(len) + 1, static_cast<int>(2 * hl) + 1},
                     Rect{text_x + tb.left, axes.legend_baseline + tb.top, tb.right - tb.left,
                          tb.bottom - tb.top});
  } else {
    r.legend_value = 0;
  }
  return r;
}

// ---------------------------------------------------------------- scalars

void drawScalarMap(Canvas& canvas, const Axes& axes, const analysis::ScalarField& field,
                   const std::string& map, double min, double max,
                   const ScalarMapOptions& options) {
  analysis::colourMap(map, 0);
  if (!(min < max) || !std::isfinite(min) || !std::isfinite(max))
    throw Error("scalar map: colour range must satisfy min < max, got [" + format("%g", min) +
                ", " + format("%g", max) + "]");
  const analysis::FieldGrid& g = field.grid;
  if (field.value.size() < g.size()) return;
  ClipTo clip(canvas, axes.plot);
  cairo_t* cr = canvas.cairo();
  if (options.clip_radius > 0) {
    cairo_new_path(cr);
    cairo_arc(cr, axes.pixelX(options.clip_cx), axes.pixelY(options.clip_cy),
              options.clip_radius * axes.scale, 0, kTwoPi);
    cairo_clip(cr);
  }
  // Cells edge to edge without antialiasing, each reaching a little under
  // the neighbours drawn after it (right, above): no seams between cells in
  // any format, whatever the viewer's antialiasing.
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  auto drawn = [&](int i, int j) {
    if (i >= g.nx || j >= g.ny) return false;
    const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
    if (!std::isfinite(field.value[k])) return false;
    return !(options.min_count > 0 &&
             (k >= field.count.size() || field.count[k] < options.min_count));
  };
  constexpr double kOverlap = 0.6;  // [px]
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (!drawn(i, j)) continue;
      const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
      const double xa = axes.fieldPixelX(g.x0 + i * g.dx),
                   xb = axes.fieldPixelX(g.x0 + (i + 1) * g.dx) + (drawn(i + 1, j) ? kOverlap : 0);
      const double ya = axes.fieldPixelY(g.y0 + (j + 1) * g.dy) - (drawn(i, j + 1) ? kOverlap : 0),
                   yb = axes.fieldPixelY(g.y0 + j * g.dy);
      cairo_new_path(cr);
      cairo_rectangle(cr, std::min(xa, xb), std::min(ya, yb), std::abs(xb - xa), std::abs(yb - ya));
      setColour(cr, analysis::colourMap(map, (field.value[k] - min) / (max - min)));
      cairo_fill(cr);
    }
}

namespace {

using Polyline = std::vector<analysis::Point2>;

// Chains segments sharing bit-identical endpoints into polylines.
std::vector<Polyline> chain(const std::vector<analysis::Segment>& segs) {
  using Key = std::pair<double, double>;
  std::multimap<Key, std::size_t> ends;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    ends.emplace(Key{segs[s].a.x, segs[s].a.y}, s);
    ends.emplace(Key{segs[s].b.x, segs[s].b.y}, s);
  }
  std::vector<char> used(segs.size(), 0);
  auto take = [&](const analysis::Point2& at) -> std::optional<analysis::Point2> {
    auto [lo, hi] = ends.equal_range(Key{at.x, at.y});
    for (auto it = lo; it != hi; ++it) {
      const std::size_t s = it->second;
      if (used[s]) continue;
      used[s] = 1;
      const analysis::Segment& g = segs[s];
      return (g.a.x == at.x && g.a.y == at.y) ? g.b : g.a;
    }
    return std::nullopt;
  };
  std::vector<Polyline> lines;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    if (used[s]) continue;
    used[s] = 1;
    Polyline fwd{segs[s].a, segs[s].b};
    while (auto n = take(fwd.back())) fwd.push_back(*n);
    Polyline back{segs[s].a};
    while (auto n = take(back.back())) back.push_back(*n);
    Polyline line(back.rbegin(), back.rend());
    line.insert(line.end(), fwd.begin() + 1, fwd.end());
    lines.push_back(std::move(line));
  }
  return lines;
}

bool overlaps(const Rect& a, const Rect& b) {
  return a.x < b.right() && b.x < a.right() && a.y < b.bottom() && b.y < a.bottom();
}

bool insideRect(const Rect& inner, const Rect& outer) {
  return inner.x >= outer.x && inner.y >= outer.y && inner.right() <= outer.right() &&
         inner.bottom() <= outer.bottom();
}

}  // namespace

void drawHaloText(Canvas& canvas, const Font& font, int x, int baseline, const std::string& text,
                  int px, Rgba colour, Rgba halo, int halo_px) {
  const TextBounds b = font.bounds(text, px);
  if (b.empty()) return;
  if (halo_px > 0) {
    cairo_t* cr = canvas.cairo();
    cairo_save(cr);
    cairo_new_path(cr);
    font.path(canvas, x, baseline, text, px);
    cairo_set_line_width(cr, 2.0 * halo_px);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    setColour(cr, halo);
    cairo_stroke(cr);
    cairo_restore(cr);
  }
  font.draw(canvas, x, baseline, text, px, colour);
}

ContourResult drawContours(Canvas& canvas, const Axes& axes, const analysis::ScalarField& field,
                           const std::vector<double>& levels, const ContourStyle& style) {
  if (!style.map.empty()) analysis::colourMap(style.map, 0);
  ContourResult result;
  double step = style.label_step;
  if (!(step > 0)) {
    std::vector<double> sorted(levels);
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 1; i < sorted.size(); ++i) {
      const double d = sorted[i] - sorted[i - 1];
      if (d > 0 && (!(step > 0) || d < step)) step = d;
    }
  }
  struct Pending {
    double level;
    Rgba colour;
    std::vector<Polyline> lines;  // pixels
  };
  std::vector<Pending> pending;
  {
    ClipTo clip(canvas, axes.plot);
    for (double level : levels) {
      const std::vector<analysis::Segment> segs = analysis::contourSegments(field, level);
      if (segs.empty()) continue;
      Rgba colour = style.colour;
      if (!style.map.empty() && style.colour_min < style.colour_max)
        colour = analysis::colourMap(
            style.map, (level - style.colour_min) / (style.colour_max - style.colour_min));
      for (const analysis::Segment& s : segs)
        drawLine(canvas, axes.fieldPixelX(s.a.x), axes.fieldPixelY(s.a.y), axes.fieldPixelX(s.b.x),
                 axes.fieldPixelY(s.b.y), style.width_px, colour);
      result.segments += static_cast<int>(segs.size());
      Pending p{level, colour, chain(segs)};
      for (Polyline& line : p.lines)
        for (analysis::Point2& q : line) q = {axes.fieldPixelX(q.x), axes.fieldPixelY(q.y)};
      pending.push_back(std::move(p));
    }
  }
  if (!style.labels) return result;
  const Font& font = axes.textFont();
  const Rect inner{axes.plot.x + 2, axes.plot.y + 2, axes.plot.w - 4, axes.plot.h - 4};
  for (const Pending& p : pending) {
    const std::string text = formatTick(p.level, step > 0 ? step : std::abs(p.level));
    const TextBounds tb = font.bounds(text, style.label_px);
    if (tb.empty()) continue;
    const int tw = tb.right - tb.left, th = tb.bottom - tb.top;
    // Candidates every few pixels along every line long enough to carry the
    // label; the best one is far from earlier labels and the areas to avoid,
    // on a fairly straight stretch of a long line.
    const int pad = style.halo_px + 1;
    double best_score = -1e300;
    Rect best_box;
    int best_x = 0, best_baseline = 0;
    for (const Polyline& line : p.lines) {
      std::vector<double> arc(line.size(), 0.0);
      for (std::size_t i = 1; i < line.size(); ++i)
        arc[i] = arc[i - 1] + std::hypot(line[i].x - line[i - 1].x, line[i].y - line[i - 1].y);
      const double len = arc.back();
      if (len < tw * 1.5) continue;
      auto pointAt = [&](double want) {
        want = std::clamp(want, 0.0, len);
        const std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(
            1, std::lower_bound(arc.begin(), arc.end(), want) - arc.begin()));
        const std::size_t j = std::min(i, line.size() - 1);
        const double d = arc[j] - arc[j - 1];
        const double t = d > 0 ? (want - arc[j - 1]) / d : 0;
        return analysis::Point2{line[j - 1].x + t * (line[j].x - line[j - 1].x),
                                line[j - 1].y + t * (line[j].y - line[j - 1].y)};
      };
      const double step = std::max(6.0, len / 60);
      for (double sarc = 0.75 * tw; sarc <= len - 0.75 * tw; sarc += step) {
        const analysis::Point2 at = pointAt(sarc);
        const int x = static_cast<int>(std::lround(at.x - tw / 2.0 - tb.left));
        const int baseline = static_cast<int>(std::lround(at.y + th / 2.0 - tb.bottom));
        const Rect box{x + tb.left - pad, baseline + tb.top - pad, tw + 2 * pad, th + 2 * pad};
        if (!insideRect(box, inner)) continue;
        bool clash = false;
        for (const Rect& r : result.label_boxes) clash = clash || overlaps(r, box);
        for (const Rect& r : style.avoid) clash = clash || overlaps(r, box);
        if (clash) continue;
        // Distance (pixels) from the box centre to earlier labels and avoided areas.
        const double bx = box.x + box.w / 2.0, by = box.y + box.h / 2.0;
        double room = 250;
        auto away = [&](const Rect& r) {
          const double dx = std::max({r.x - bx, 0.0, bx - r.right()});
          const double dy = std::max({r.y - by, 0.0, by - r.bottom()});
          room = std::min(room, std::hypot(dx, dy));
        };
        for (const Rect& r : result.label_boxes) away(r);
        for (const Rect& r : style.avoid) away(r);
        // Straightness: the turn between the chords before and after.
        const analysis::Point2 a = pointAt(sarc - 0.6 * tw), b = pointAt(sarc + 0.6 * tw);
        const double t1 = std::atan2(at.y - a.y, at.x - a.x),
                     t2 = std::atan2(b.y - at.y, b.x - at.x);
        double turn = std::abs(t2 - t1);
        if (turn > kPi) turn = 2 * kPi - turn;
        const double centred = 1 - std::abs(sarc / len - 0.5);  // the middle of a line reads best
        const double score = room + 0.08 * std::min(len, 600.0) - 60 * turn + 20 * centred;
        if (score > best_score)
          best_score = score, best_box = box, best_x = x, best_baseline = baseline;
      }
    }
    if (best_score > -1e300) {
      drawHaloText(canvas, font, best_x, best_baseline, text, style.label_px, style.label_text,
                   style.halo, style.halo_px);
      result.label_boxes.push_back(best_box);
      result.labelled.push_back(p.level);
    }
  }
  return result;
}

// ---------------------------------------------------------------- markers

void strokeCircle(Canvas& canvas, const Axes& axes, double cx, double cy, double radius,
                  double width_px, Rgba colour) {
  if (!(radius > 0) || !(width_px > 0)) return;
  ClipTo clip(canvas, axes.plot);
  strokeRing(canvas, axes.pixelX(cx), axes.pixelY(cy), radius * axes.scale, width_px, colour);
}

void fillSector(Canvas& canvas, const Axes& axes, double cx, double cy, double r_inner,
                double r_outer, double a0, double a1, Rgba colour) {
  if (!(r_outer > r_inner) || !std::isfinite(a0) || !std::isfinite(a1)) return;
  const bool full = std::abs(a1 - a0) >= kTwoPi;
  double sweep = std::fmod(a1 - a0, kTwoPi);
  if (sweep < 0) sweep += kTwoPi;
  if (!full && !(sweep > 0)) return;
  const double pcx = axes.pixelX(cx), pcy = axes.pixelY(cy), s = axes.scale;
  ClipTo clip(canvas, axes.plot);
  cairo_t* cr = canvas.cairo();
  cairo_new_path(cr);
  if (full) {
    cairo_arc(cr, pcx, pcy, r_outer * s, 0, kTwoPi);
    if (r_inner > 0) {
      cairo_new_sub_path(cr);
      cairo_arc_negative(cr, pcx, pcy, r_inner * s, kTwoPi, 0);
    }
  } else {
    // y up in axes, y down in pixels: counter-clockwise in the data is
    // negative in Cairo's angle.
    cairo_arc_negative(cr, pcx, pcy, r_outer * s, -a0, -(a0 + sweep));
    if (r_inner > 0)
      cairo_arc(cr, pcx, pcy, r_inner * s, -(a0 + sweep), -a0);
    else
      cairo_line_to(cr, pcx, pcy);
    cairo_close_path(cr);
  }
  setColour(cr, colour);
  cairo_fill(cr);
}

ContactZoneAngles contactZoneAngles(double alpha_rad) {
  auto wrap = [](double a) {
    a = std::fmod(a + kPi, kTwoPi);
    if (a < 0) a += kTwoPi;
    return a - kPi;
  };
  const double n = wrap(-alpha_rad);
  return {n, wrap(n - kPi), n};
}

void drawRisingHalf(Canvas& canvas, const Axes& axes, const ContactZoneMarkers& m) {
  if (!std::isfinite(m.rising_from) || !std::isfinite(m.rising_to) || !(m.pan_radius > 0)) return;
  if (m.rising_outside) {
    const double band = 10.0 / axes.scale;  // 10 px wide, a few px outside the rim
    const double r0 = m.pan_radius + 3.0 / axes.scale;
    Rgba c = m.rising_colour;
    c.a = static_cast<std::uint8_t>(std::min(255, c.a * 4));
    fillSector(canvas, axes, 0, 0, r0, r0 + band, m.rising_from, m.rising_to, c);
  } else {
    fillSector(canvas, axes, 0, 0, 0, m.pan_radius, m.rising_from, m.rising_to, m.rising_colour);
  }
}

namespace {

double angleBetween(double a, double b) {
  double d = std::fmod(std::abs(a - b), kTwoPi);
  return d > kPi ? kTwoPi - d : d;
}

// The rising half's label outside the rim, near the middle of its arc but
// away from label_avoid_azimuth.
void drawRisingLabel(Canvas& canvas, const Axes& axes, const ContactZoneMarkers& m) {
  if (m.rising_label.empty() || !std::isfinite(m.rising_from) || !std::isfinite(m.rising_to) ||
      !(m.pan_radius > 0))
    return;
  double sweep = std::fmod(m.rising_to - m.rising_from, kTwoPi);
  if (sweep < 0) sweep += kTwoPi;
  if (std::abs(m.rising_to - m.rising_from) >= kTwoPi) sweep = kTwoPi;
  double at = m.rising_from + 0.5 * sweep;
  if (std::isfinite(m.label_avoid_azimuth)) {
    double best = -1;
    for (double f : {0.5, 0.35, 0.65, 0.2, 0.8}) {
      const double cand = m.rising_from + f * sweep;
      const double d = angleBetween(cand, m.label_avoid_azimuth);
      if (d >= degToRad(35)) {
        at = cand;
        break;
      }
      if (d > best) best = d, at = cand;
    }
  }
  const double ux = std::cos(at), uy = -std::sin(at);
  const Font& font = axes.textFont();
  const int px = axes.style.tick_px;
  const TextBounds tb = font.bounds(m.rising_label, px);
  if (tb.empty()) return;
  const double w = tb.right - tb.left, h = tb.bottom - tb.top;
  const double half = 0.5 * (std::abs(ux) * w + std::abs(uy) * h);
  const double reach = m.pan_radius * axes.scale + (m.rising_outside ? 3 + 10 : 0) + 8 + half;
  const double cx = axes.pixelX(0) + ux * reach, cy = axes.pixelY(0) + uy * reach;
  int x = static_cast<int>(std::lround(cx - w / 2 - tb.left));
  int baseline = static_cast<int>(std::lround(cy + h / 2 - tb.bottom));
  x = std::clamp(x, axes.plot.x + 2 - tb.left, axes.plot.right() - 2 - tb.right);
  baseline = std::clamp(baseline, axes.plot.y + 2 - tb.top, axes.plot.bottom() - 2 - tb.bottom);
  // The shade's hue, dark enough to read.
  const Rgba c = {static_cast<std::uint8_t>(m.rising_colour.r / 2),
                  static_cast<std::uint8_t>(m.rising_colour.g / 2),
                  static_cast<std::uint8_t>(std::min(255, m.rising_colour.b / 2 + 40)), 255};
  drawHaloText(canvas, font, x, baseline, m.rising_label, px, c, axes.style.background, 2);
}

}  // namespace

void drawContactZoneMarkers(Canvas& canvas, const Axes& axes, const ContactZoneMarkers& m) {
  if (m.pan_radius > 0) strokeCircle(canvas, axes, 0, 0, m.pan_radius, m.rim_px, m.rim_colour);
  drawRisingLabel(canvas, axes, m);
  if (!m.normal_arrows || !(m.pan_radius > 0)) return;
  const Font& font = axes.textFont();
  const int px = axes.style.label_px;
  const double len = m.normal_length * m.pan_radius * axes.scale;
  const double cx = axes.pixelX(0), cy = axes.pixelY(0);
  const double shaft = 2.4, hl = std::min(16.0, 0.3 * len), hw = hl * 0.75;
  for (int sign : {1, -1}) {
    const double ux = sign * std::cos(m.normal_azimuth), uy = -sign * std::sin(m.normal_azimuth);
    {
      ClipTo clip(canvas, axes.plot);
      drawArrow(canvas, cx, cy, cx + ux * len, cy + uy * len, shaft, hl, hw, m.arrow_colour);
    }
    const std::string text = sign > 0 ? "n" : "\u2212n";
    const TextBounds tb = font.bounds(text, px);
    if (tb.empty()) continue;
    // Beyond the tip, the text's centre 0.5 em + half its size further out.
    const double w = tb.right - tb.left, h = tb.bottom - tb.top;
    const double reach = 6 + 0.5 * (std::abs(ux) * w + std::abs(uy) * h);
    const double tx = cx + ux * (len + reach), ty = cy + uy * (len + reach);
    drawHaloText(canvas, font, static_cast<int>(std::lround(tx - w / 2 - tb.left)),
                 static_cast<int>(std::lround(ty + h / 2 - tb.bottom)), text, px, m.arrow_colour,
                 axes.style.background, 2);
  }
  const double dot = 3.0;
  fillDisc(canvas, cx, cy, dot, m.arrow_colour);
}

void drawAzimuthMarker(Canvas& canvas, const Axes& axes, double azimuth, double rim_radius,
                       double radius, const std::string& label, Rgba colour) {
  if (!std::isfinite(azimuth)) return;
  const double ux = std::cos(azimuth), uy = -std::sin(azimuth);  // pixels, y down
  const double cx = axes.pixelX(0), cy = axes.pixelY(0);
  const double r_tip = rim_radius * axes.scale + 4, size = 16;
  const double tx = cx + ux * r_tip, ty = cy + uy * r_tip;
  const double bx = cx + ux * (r_tip + size), by = cy + uy * (r_tip + size);
  const double hw = size * 0.5;
  {
    ClipTo clip(canvas, axes.plot);
    fillTriangle(canvas, tx, ty, bx - uy * hw, by + ux * hw, bx + uy * hw, by - ux * hw, colour);
    if (radius > 0) {
      const double px = cx + ux * radius * axes.scale, py = cy + uy * radius * axes.scale;
      const double rr = std::max(7.0, 0.55 * axes.scale);
      // A white ring under a coloured one: visible on any fill.
      for (int pass = 0; pass < 2; ++pass) {
        const Rgba c = pass == 0 ? axes.style.background : colour;
        const double w = pass == 0 ? 5.0 : 2.4;
        strokeCircle(canvas, axes, axes.dataX(px), axes.dataY(py), rr / axes.scale, w, c);
      }
    }
  }
  if (!label.empty()) {
    const Font& font = axes.textFont();
    const int fpx = axes.style.tick_px;
    const TextBounds tb = font.bounds(label, fpx);
    if (tb.empty()) return;
    const double w = tb.right - tb.left, h = tb.bottom - tb.top;
    const double reach = r_tip + size + 6 + 0.5 * (std::abs(ux) * w + std::abs(uy) * h);
    const double lx = cx + ux * reach, ly = cy + uy * reach;
    int x = static_cast<int>(std::lround(lx - w / 2 - tb.left));
    int baseline = static_cast<int>(std::lround(ly + h / 2 - tb.bottom));
    // Keep it inside the plot.
    x = std::clamp(x, axes.plot.x + 2 - tb.left, axes.plot.right() - 2 - tb.right);
    baseline = std::clamp(baseline, axes.plot.y + 2 - tb.top, axes.plot.bottom() - 2 - tb.bottom);
    drawHaloText(canvas, font, x, baseline, label, fpx, colour, axes.style.background, 2);
  }
}

// ---------------------------------------------------------------- whole figures

namespace {

void checkSigma(const FigureInfo& info) {
  if (!(info.sigma > 0) || !std::isfinite(info.sigma))
    throw Error("figure: sigma must be > 0 (the axes' length unit), not " +
                format("%g", info.sigma));
  if (info.width < 64) throw Error("figure: width " + std::to_string(info.width) + " is too small");
}

struct Range {
  double x0, x1, y0, y1;
};

Range gridRange(const analysis::FieldGrid& g, double unit) {
  const double xa = g.x0 / unit, xb = (g.x0 + g.nx * g.dx) / unit;
  const double ya = g.y0 / unit, yb = (g.y0 + g.ny * g.dy) / unit;
  return {std::min(xa, xb), std::max(xa, xb), std::min(ya, yb), std::max(ya, yb)};
}

Canvas makeCanvas(const FigureInfo& info, const Range& r, const AxesLayoutOptions& o, Axes& axes) {
  const int height =
      info.height > 0 ? info.height : Axes::fittedHeight(info.width, r.x0, r.x1, r.y0, r.y1, o);
  Canvas canvas(info.width, height);
  clearFigure(canvas, info.style);
  axes = Axes::layout({0, 0, info.width, height}, r.x0, r.x1, r.y0, r.y1, info.sigma, o);
  return canvas;
}

std::string axisLabel(const std::string& name, const std::string& unit) {
  return name + " / " + unit;
}

std::string degrees(double rad) {
  double d = radToDeg(rad);
  if (std::abs(d) < 0.5) d = 0;
  return trueMinus(format("%.0f", d)) + "\u00b0";
}

// Passes of a 1-2-1 (separable) smoothing over finite neighbours.
analysis::ScalarField smoothed(const analysis::ScalarField& f, int passes) {
  analysis::ScalarField out = f;
  const int nx = f.grid.nx, ny = f.grid.ny;
  if (out.value.size() < f.grid.size()) return out;
  std::vector<double> tmp(out.value.size());
  for (int p = 0; p < passes; ++p)
    for (int dir = 0; dir < 2; ++dir) {
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j;
          const double v = out.value[k];
          if (!std::isfinite(v)) {
            tmp[k] = v;
            continue;
          }
          double sum = 2 * v, w = 2;
          for (int s : {-1, 1}) {
            const int ii = dir == 0 ? i + s : i, jj = dir == 1 ? j + s : j;
            if (ii < 0 || jj < 0 || ii >= nx || jj >= ny) continue;
            const double n =
                out.value[static_cast<std::size_t>(ii) + static_cast<std::size_t>(nx) * jj];
            if (std::isfinite(n)) sum += n, w += 1;
          }
          tmp[k] = sum / w;
        }
      out.value.swap(tmp);
    }
  return out;
}

// The top [axis units] of the highest row of cells that get an arrow; NaN if
// no cell does.
double highestArrowRowTop(const analysis::VectorField& field, std::int64_t min_count, double unit) {
  const analysis::FieldGrid& g = field.grid;
  double top = std::nan("");
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
      if (k >= field.count.size() || k >= field.u.size() || k >= field.v.size()) continue;
      if (field.count[k] < min_count || !std::isfinite(field.u[k]) || !std::isfinite(field.v[k]))
        continue;
      const double row_top = std::max(g.y0 + j * g.dy, g.y0 + (j + 1) * g.dy) / unit;
      if (!(row_top <= top)) top = row_top;
    }
  return top;
}

// The pan in a vertical section (axis units): bottom, side wall lines up to
// the lid (or the top of the plot) and the lid.
void drawSectionOutline(Canvas& canvas, const Axes& axes, double radius, double slope, double lid) {
  const Rgba colour{110, 110, 110, 255};
  const double width = 2.0;
  ClipTo clip(canvas, axes.plot);
  auto line = [&](double s0, double z0, double s1, double z1) {
    drawLine(canvas, axes.pixelX(s0), axes.pixelY(z0), axes.pixelX(s1), axes.pixelY(z1), width,
             colour);
  };
  line(-radius, -slope * radius, radius, slope * radius);
  for (double side : {-1.0, 1.0}) {
    const double s = side * radius;
    line(s, slope * s, s, lid > 0 ? lid + slope * s : axes.y_max);
  }
  if (lid > 0) line(-radius, lid - slope * radius, radius, lid + slope * radius);
}

}  // namespace

namespace {

// What velocityFigure draws where: the data range, the layout options and
// the decorations.
struct VelocityLayout {
  Range r;
  AxesLayoutOptions o;
  bool plan = false, rotation = false, outline = false;
  double rotation_radius = 0, lid = 0;  // [axis units]
};

VelocityLayout velocityLayout(const analysis::VectorField& field, const FigureInfo& info) {
  checkSigma(info);
  if (field.grid.nx <= 0 || field.grid.ny <= 0)
    throw Error("velocity figure: the field has no cells");
  VelocityLayout l;
  Range& r = l.r;
  AxesLayoutOptions& o = l.o;
  r = gridRange(field.grid, info.sigma);
  l.plan = field.x_name == "x" && field.y_name == "y";

  o.title = info.title, o.subtitle = info.subtitle, o.style = info.style;
  o.x_label = axisLabel(field.x_name, info.unit_name);
  o.y_label = axisLabel(field.y_name, info.unit_name);
  const ArrowStyle& as = info.arrows;
  o.legend = as.length == ArrowLength::Magnitude && as.legend;
  o.colour_bar = as.by_magnitude && as.colour_bar;
  o.colour_label = as.colour_label;
  // The colour range and sample threshold do not depend on the layout (only
  // on the field).
  Axes probe;
  probe.unit = info.sigma;
  const ArrowFieldResult scale = arrowFieldScale(probe, field, as);
  o.colour_min = scale.colour_min, o.colour_max = scale.colour_max;
  l.rotation = l.plan && info.rotation_sense != 0 && info.pan_radius > 0;
  l.rotation_radius = info.pan_radius / info.sigma + 1.2;
  if (l.rotation) {
    // Room for the arc outside the rim.
    const double reach = l.rotation_radius + 1.0;
    r.x0 = std::min(r.x0, -reach), r.x1 = std::max(r.x1, reach);
    r.y0 = std::min(r.y0, -reach), r.y1 = std::max(r.y1, reach);
  }
  l.outline = field.x_name == "s" && field.y_name == "z" && info.draw_rim && info.pan_radius > 0;
  l.lid = info.lid_height > 0 ? info.lid_height / info.sigma : 0;
  if (l.outline) {
    const double radius = info.pan_radius / info.sigma;
    // Room for the wall lines inside the frame.
    r.x0 = std::min(r.x0, -radius - 0.5), r.x1 = std::max(r.x1, radius + 0.5);
    // The z axis ends a little above the bed (the grid reaches far above it),
    // or just above the lid.
    double top = highestArrowRowTop(field, scale.min_count, info.sigma) + 1.0;
    if (l.lid > 0) top = std::min(top, l.lid + std::abs(info.section_bottom_slope) * radius + 0.3);
    if (std::isfinite(top) && top > r.y0 + 1) r.y1 = std::min(r.y1, top);
  }
  return l;
}

}  // namespace

Axes velocityFigureAxes(const analysis::VectorField& field, const FigureInfo& info) {
  const VelocityLayout l = velocityLayout(field, info);
  const int height = info.height > 0
                         ? info.height
                         : Axes::fittedHeight(info.width, l.r.x0, l.r.x1, l.r.y0, l.r.y1, l.o);
  return Axes::layout({0, 0, info.width, height}, l.r.x0, l.r.x1, l.r.y0, l.r.y1, info.sigma, l.o);
}

Canvas velocityFigure(const analysis::VectorField& field, const FigureInfo& info) {
  const VelocityLayout l = velocityLayout(field, info);
  ArrowStyle as = info.arrows;
  // Arrows of rim cells would cross the rim (a lab-frame grid reaches past
  // it: the pan orbits).
  if (l.plan && info.draw_rim && info.pan_radius > 0 && !(as.clip_radius > 0))
    as.clip_radius = info.pan_radius / info.sigma;
  const bool plan = l.plan, rotation = l.rotation, outline = l.outline;
  const double rotation_radius = l.rotation_radius, lid = l.lid;
  Axes axes;
  Canvas canvas = makeCanvas(info, l.r, l.o, axes);
  if (plan && info.draw_rim && info.pan_radius > 0)
    strokeCircle(canvas, axes, 0, 0, info.pan_radius / info.sigma, 1.6, Rgba{150, 150, 150, 255});
  if (outline)
    drawSectionOutline(canvas, axes, info.pan_radius / info.sigma, info.section_bottom_slope, lid);
  drawArrowField(canvas, axes, field, as);
  if (rotation) {
    const double a0 = degToRad(25), a1 = degToRad(65);
    drawRotationArrow(canvas, axes, rotation_radius, info.rotation_sense > 0 ? a0 : a1,
                      info.rotation_sense > 0 ? a1 : a0, info.rotation_label,
                      Rgba{170, 40, 30, 255});
  }
  drawAxes(canvas, axes);
  return canvas;
}

void drawRotationArrow(Canvas& canvas, const Axes& axes, double radius, double a_from, double a_to,
                       const std::string& label, Rgba colour) {
  std::vector<double> xs, ys;
  constexpr int kPoints = 33;
  for (int k = 0; k < kPoints; ++k) {
    const double a = a_from + (a_to - a_from) * k / (kPoints - 1);
    xs.push_back(axes.pixelX(radius * std::cos(a)));
    ys.push_back(axes.pixelY(radius * std::sin(a)));
  }
  ClipTo clip(canvas, axes.plot);
  drawCurvedArrow(canvas, xs, ys, 2.6, 15, 13, colour);
  if (label.empty()) return;
  const Font& font = axes.textFont();
  const int px = axes.style.tick_px;
  const TextBounds b = font.bounds(label, px);
  // Outside the arc at its middle, pushed out along the radius.
  const double am = 0.5 * (a_from + a_to);
  const double cx = axes.pixelX((radius + 0.4) * std::cos(am)) + 6 * std::cos(am);
  const double cy = axes.pixelY((radius + 0.4) * std::sin(am)) - 6 * std::sin(am);
  int x = static_cast<int>(std::lround(std::cos(am) >= 0 ? cx - b.left : cx - b.right));
  int baseline = static_cast<int>(std::lround(std::sin(am) >= 0 ? cy - b.bottom : cy - b.top));
  x = std::clamp(x, axes.plot.x + 2 - b.left, axes.plot.right() - 2 - b.right);
  baseline = std::clamp(baseline, axes.plot.y + 2 - b.top, axes.plot.bottom() - 2 - b.bottom);
  drawHaloText(canvas, font, x, baseline, label, px, colour, axes.style.background, 2);
}

std::string pressurePeakText(const analysis::PressurePeak& peak, double sigma,
                             const std::string& unit_name) {
  std::string s = "maximum at \u03b8 \u2212 \u03c9t = " + degrees(peak.azimuth);
  if (sigma > 0) s += " (r = " + format("%.1f", peak.radius / sigma) + " " + unit_name + ")";
  const analysis::CircularStats& b = peak.block_maxima;
  if (b.samples > 0) {
    s += ", block maxima ";
    if (std::isfinite(b.spread))
      s += degrees(b.mean) + " \u00b1 " + format("%.0f", radToDeg(b.spread)) + "\u00b0";
    else
      s += "without preferred direction";
    s += " (n = " + std::to_string(b.samples) + ")";
  }
  return s;
}

Canvas pressureFigure(const analysis::ScalarField& field, const analysis::PressurePeak& peak,
                      const FigureInfo& info) {
  checkSigma(info);
  if (field.grid.nx <= 0 || field.grid.ny <= 0)
    throw Error("pressure figure: the field has no cells");
  analysis::colourMap(info.pressure_map, 0);
  const double unit = info.sigma;
  const double R = info.pan_radius > 0 ? info.pan_radius / unit : 0;
  Range r = gridRange(field.grid, unit);
  // Room outside the rim for the rising band and the maximum's marker.
  const double reach = R > 0 ? R + 2.2 : 0;
  r.x0 = std::min(r.x0, -reach), r.x1 = std::max(r.x1, reach);
  r.y0 = std::min(r.y0, -reach), r.y1 = std::max(r.y1, reach);

  double pmin = info.pressure_min, pmax = info.pressure_max;
  if (!(pmin < pmax)) {
    pmin = 0, pmax = 0;
    for (double v : field.value)
      if (std::isfinite(v)) pmax = std::max(pmax, v);
    if (!(pmax > 0)) pmax = 1;
  }

  AxesLayoutOptions o;
  o.title = info.title, o.style = info.style;
  o.subtitle = info.subtitle;
  if (info.peak_marker)
    o.subtitle += (o.subtitle.empty() ? "" : "; ") + pressurePeakText(peak, unit, info.unit_name);
  // The map's frame turns with the pan's orbit (theta = omega t along +x).
  o.x_label = axisLabel(field.x_name + "\u2032", info.unit_name) + " (turning with \u03c9t)";
  o.y_label = axisLabel(field.y_name + "\u2032", info.unit_name) + " (turning with \u03c9t)";
  o.colour_bar = true;
  o.colour_min = pmin, o.colour_max = pmax, o.colour_label = info.colour_label;
  Axes axes;
  Canvas canvas = makeCanvas(info, r, o, axes);

  ContactZoneMarkers m;
  m.pan_radius = R;
  m.normal_azimuth = info.normal_azimuth;
  m.rising_from = info.rising_from, m.rising_to = info.rising_to;
  m.rising_outside = info.pressure_fill;
  if (info.peak_marker) m.label_avoid_azimuth = peak.azimuth;

  if (!info.pressure_fill) drawRisingHalf(canvas, axes, m);
  ScalarMapOptions so;
  so.clip_radius = R;  // squares without hits are measured zeros: drawn
  if (info.pressure_fill) drawScalarMap(canvas, axes, field, info.pressure_map, pmin, pmax, so);
  ContourStyle cs;
  if (info.pressure_fill) {
    cs.colour = {15, 15, 15, 200};
    cs.width_px = 1.4;
  } else {
    cs.map = info.pressure_map, cs.colour_min = pmin, cs.colour_max = pmax;
    cs.width_px = 2.2;
  }
  // Squares reaching beyond the contact disc (R - sigma/2) collect fewer
  // hits than their area suggests: left out of the contours, else every level
  // would also run along the edge.
  analysis::ScalarField contoured = field;
  const double contour_r =
      info.contour_radius < 0 ? info.pan_radius - info.sigma : info.contour_radius;
  if (contour_r > 0)
    for (int j = 0; j < field.grid.ny; ++j)
      for (int i = 0; i < field.grid.nx; ++i)
        if (std::hypot(field.grid.centreX(i), field.grid.centreY(j)) > contour_r * (1 + 1e-12))
          contoured
              .value[static_cast<std::size_t>(i) + static_cast<std::size_t>(field.grid.nx) * j] =
              std::nan("");
  if (info.contour_smoothing > 0) contoured = smoothed(contoured, info.contour_smoothing);
  // Levels over the contoured squares, unless the caller fixed the range.
  double lmin = pmin, lmax = pmax;
  if (!(info.pressure_min < info.pressure_max)) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : contoured.value)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (lo < hi) lmin = lo, lmax = hi;
  }
  const std::vector<double> levels = analysis::contourLevels(lmin, lmax, info.contour_count);
  // Keep labels off the n / −n arrows and the maximum's ring.
  if (m.normal_arrows && R > 0) {
    const double len = m.normal_length * R * axes.scale + 30;
    for (double d = -len; d <= len; d += 10) {
      const double x = axes.pixelX(0) + d * std::cos(m.normal_azimuth);
      const double y = axes.pixelY(0) - d * std::sin(m.normal_azimuth);
      cs.avoid.push_back({static_cast<int>(x) - 12, static_cast<int>(y) - 12, 24, 24});
    }
  }
  if (info.peak_marker && std::isfinite(peak.azimuth)) {
    const double rr = std::max(7.0, 0.55 * axes.scale) + 4;
    const double x = axes.pixelX(peak.radius / unit * std::cos(peak.azimuth));
    const double y = axes.pixelY(peak.radius / unit * std::sin(peak.azimuth));
    cs.avoid.push_back({static_cast<int>(x - rr), static_cast<int>(y - rr),
                        static_cast<int>(2 * rr) + 1, static_cast<int>(2 * rr) + 1});
  }
  drawContours(canvas, axes, contoured, levels, cs);
  if (info.pressure_fill) drawRisingHalf(canvas, axes, m);
  drawContactZoneMarkers(canvas, axes, m);
  if (info.peak_marker && R > 0 && std::isfinite(peak.azimuth))
    drawAzimuthMarker(canvas, axes, peak.azimuth, R, peak.radius / unit, "max",
                      Rgba{200, 30, 30, 255});
  drawFigureColourBar(canvas, axes, info.pressure_map, pmin, pmax, info.colour_label);
  drawAxes(canvas, axes);
  return canvas;
}

}  // namespace panflow::figures
