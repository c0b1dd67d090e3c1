// The speed-against-accuracy chart and the stability map (see
// chart_figures.hpp), laid out with PlotAxes and the legend and grid helpers
// the sweep figures use.
#include "panflow/figures/chart_figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "figure_internal.hpp"
#include "panflow/analysis/colour_maps.hpp"
#include "panflow/core/error.hpp"

namespace panflow::figures {

using namespace detail;
using analysis::ChartEntry;
using analysis::StabilityCell;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Rgba kGreyed{150, 150, 150, 255};
const Rgba kReferenceInk{20, 20, 20, 255};

// Filled polygon (even-odd rule).
void fillPolygon(Canvas& canvas, const std::vector<std::pair<double, double>>& v, Rgba colour) {
  if (v.size() < 3) return;
  cairo_t* cr = canvas.cairo();
  cairo_save(cr);
  cairo_new_path(cr);
  cairo_move_to(cr, v[0].first, v[0].second);
  for (std::size_t i = 1; i < v.size(); ++i) cairo_line_to(cr, v[i].first, v[i].second);
  cairo_close_path(cr);
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
  setColour(cr, colour);
  cairo_fill(cr);
  cairo_restore(cr);
}

// A marker of "radius" r about (cx, cy): the shapes are sized to look about
// equally heavy.
void fillMarker(Canvas& canvas, MarkerShape shape, double cx, double cy, double r, Rgba colour) {
  std::vector<std::pair<double, double>> v;
  switch (shape) {
    case MarkerShape::Disc:
      fillDisc(canvas, cx, cy, r, colour);
      return;
    case MarkerShape::Square: {
      const double h = 0.89 * r;
      v = {{cx - h, cy - h}, {cx + h, cy - h}, {cx + h, cy + h}, {cx - h, cy + h}};
      break;
    }
    case MarkerShape::Star: {
      const double outer = 1.6 * r, inner = 0.68 * r;
      for (int k = 0; k < 10; ++k) {
        const double a = -std::numbers::pi / 2 + k * std::numbers::pi / 5;
        const double rr = k % 2 == 0 ? outer : inner;
        v.push_back({cx + rr * std::cos(a), cy + rr * std::sin(a)});
      }
      break;
    }
  }
  fillPolygon(canvas, v, colour);
}

constexpr double kMarkerR = 6.0;

// A data marker: a halo in the background colour keeps overlapping markers
// apart; a regime that differs gets a red outline outside the halo.
void drawChartMarker(Canvas& canvas, MarkerShape shape, double cx, double cy, Rgba colour,
                     bool regime_differs, Rgba background) {
  if (regime_differs) {
    fillMarker(canvas, shape, cx, cy, kMarkerR + 4.6, kRegimeDiffersColour);
    fillMarker(canvas, shape, cx, cy, kMarkerR + 2.2, background);
  } else {
    fillMarker(canvas, shape, cx, cy, kMarkerR + 1.6, background);
  }
  fillMarker(canvas, shape, cx, cy, kMarkerR, colour);
}

void drawReferenceStar(Canvas& canvas, double cx, double cy, Rgba background) {
  fillMarker(canvas, MarkerShape::Star, cx, cy, kMarkerR + 1.4, background);
  fillMarker(canvas, MarkerShape::Star, cx, cy, kMarkerR, kReferenceInk);
}

bool completed(const ChartEntry& e) {
  return e.status == analysis::RunStatus::Completed;
}
// Drawable on the log cost axis.
bool onCostAxis(const ChartEntry& e) {
  return completed(e) && std::isfinite(e.cost) && e.cost > 0;
}

// The chart's rows and colours: points and settings in order of first
// appearance.
struct ChartIndex {
  std::vector<std::string> points;
  std::vector<std::string> settings;            // non-reference
  std::vector<std::string> reference_settings;  // of the reference entries
  std::vector<int> row, setting;                // per entry (setting: -1 for references)
};

template <typename T>
int indexIn(std::vector<T>& list, const T& s) {
  const auto it = std::find(list.begin(), list.end(), s);
  if (it != list.end()) return static_cast<int>(it - list.begin());
  list.push_back(s);
  return static_cast<int>(list.size()) - 1;
}

ChartIndex chartIndex(const std::vector<ChartEntry>& entries) {
  ChartIndex ix;
  for (const ChartEntry& e : entries) {
    ix.row.push_back(indexIn(ix.points, e.point));
    if (e.is_reference) {
      indexIn(ix.reference_settings, e.setting);
      ix.setting.push_back(-1);
    } else {
      ix.setting.push_back(indexIn(ix.settings, e.setting));
    }
  }
  return ix;
}

// The error an entry is drawn at: the reference is exact by definition.
double drawnError(const ChartEntry& e, ChartMeasure m, double sigma) {
  return e.is_reference ? 0.0 : chartError(e, m, sigma);
}

// The band of a row: the reference entry's standard error, else the first
// finite one of the row's entries.
double rowReferenceSe(const std::vector<ChartEntry>& entries, const ChartIndex& ix, int row,
                      ChartMeasure m, double sigma) {
  double any = kNaN;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (ix.row[i] != row) continue;
    const double se = chartReferenceSe(entries[i], m, sigma);
    if (!std::isfinite(se)) continue;
    if (entries[i].is_reference) return se;
    if (!std::isfinite(any)) any = se;
  }
  return any;
}

// ---------------------------------------------------------------- chart legend

struct ChartLegendRow {
  enum Kind { Reference, Setting, Failed, Band, Differs, Pareto } kind;
  std::string text;
  MarkerShape shape = MarkerShape::Disc;
  int setting = -1;     // Setting: colour index
  bool greyed = false;  // nothing of it is drawn
};

// Texts are whole: a long one widens the legend (and narrows the panels).
std::vector<ChartLegendRow> chartLegend(const std::vector<ChartEntry>& entries,
                                        const ChartIndex& ix, bool pareto_drawn) {
  std::vector<ChartLegendRow> rows;
  const bool several_points = ix.points.size() > 1;
  // A legend row's failures, each (kind, point) once.
  auto failures = [&](auto belongs) {
    std::vector<std::string> texts;
    for (const ChartEntry& e : entries) {
      if (completed(e) || !belongs(e)) continue;
      std::string t =
          "failed: " + std::string(e.failure_kind ? nameOf(*e.failure_kind) : "unknown");
      if (several_points) t += " (" + e.point + ")";
      if (std::find(texts.begin(), texts.end(), t) == texts.end()) texts.push_back(t);
    }
    for (const std::string& t : texts) rows.push_back({ChartLegendRow::Failed, t});
  };
  for (const std::string& s : ix.reference_settings) {
    auto belongs = [&](const ChartEntry& e) { return e.is_reference && e.setting == s; };
    const bool drawn = std::any_of(entries.begin(), entries.end(), [&](const ChartEntry& e) {
      return belongs(e) && onCostAxis(e);
    });
    // The setting usually says it is the reference; if not, the legend does.
    const std::string text = s.find("reference") != std::string::npos ? s
                             : s.empty()                              ? "reference"
                                                                      : "reference: " + s;
    rows.push_back({ChartLegendRow::Reference, text, MarkerShape::Star, -1, !drawn});
    failures(belongs);
  }
  for (std::size_t k = 0; k < ix.settings.size(); ++k) {
    const std::string& s = ix.settings[k];
    auto belongs = [&](const ChartEntry& e) { return !e.is_reference && e.setting == s; };
    const auto first = std::find_if(entries.begin(), entries.end(), belongs);
    const bool drawn = std::any_of(entries.begin(), entries.end(), [&](const ChartEntry& e) {
      return belongs(e) && onCostAxis(e);
    });
    rows.push_back(
        {ChartLegendRow::Setting, s, methodMarker(first->method), static_cast<int>(k), !drawn});
    failures(belongs);
  }
  rows.push_back({ChartLegendRow::Band, "reference \u00b12 SE"});
  if (std::any_of(entries.begin(), entries.end(),
                  [](const ChartEntry& e) { return onCostAxis(e) && !e.same_regime; }))
    rows.push_back({ChartLegendRow::Differs, "regime differs"});
  if (pareto_drawn) rows.push_back({ChartLegendRow::Pareto, "Pareto front"});
  return rows;
}

std::vector<std::string> legendTexts(const std::vector<ChartLegendRow>& rows) {
  std::vector<std::string> t;
  for (const ChartLegendRow& r : rows) t.push_back(r.text);
  return t;
}

// A row's drawn points in one panel: (log10 cost, error, entry index).
struct PanelPoint {
  double x, error;
  int entry;
};

std::vector<PanelPoint> panelPoints(const std::vector<ChartEntry>& entries, const ChartIndex& ix,
                                    int row, ChartMeasure m, double sigma) {
  std::vector<PanelPoint> out;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ChartEntry& e = entries[i];
    if (ix.row[i] != row || !onCostAxis(e)) continue;
    const double err = drawnError(e, m, sigma);
    if (!std::isfinite(err)) continue;
    out.push_back({std::log10(e.cost), err, static_cast<int>(i)});
  }
  return out;
}

std::vector<PanelPoint> paretoOf(const std::vector<PanelPoint>& pts) {
  std::vector<double> cost, error;
  for (const PanelPoint& p : pts) cost.push_back(p.x), error.push_back(p.error);
  std::vector<PanelPoint> front;
  for (int k : paretoFront(cost, error)) front.push_back(pts[k]);
  return front;
}

// Whether any panel has a front of two or more points (a line to draw).
bool anyParetoLine(const std::vector<ChartEntry>& entries, const ChartIndex& ix, double sigma) {
  for (int r = 0; r < static_cast<int>(ix.points.size()); ++r)
    for (int c = 0; c < kChartMeasures; ++c)
      if (paretoOf(panelPoints(entries, ix, r, static_cast<ChartMeasure>(c), sigma)).size() >= 2)
        return true;
  return false;
}

// ---------------------------------------------------------------- log axis

struct LogTicks {
  std::vector<double> values;  // log10 units
  std::vector<std::string> labels;
};

// Ticks at 1, 2, 5 times the decades when their labels fit `plot_px`, else
// at the decades, else at every k-th decade.
LogTicks logTicks(double x_min, double x_max, int plot_px, const Font& font, int px) {
  const double px_per_unit = plot_px / (x_max - x_min);
  auto candidates = [&](const std::vector<double>& mantissas, int every) {
    LogTicks t;
    for (int k = static_cast<int>(std::floor(x_min)) - 1; k <= static_cast<int>(std::ceil(x_max));
         ++k) {
      if (every > 1 && k % every != 0) continue;
      for (double m : mantissas) {
        const double v = k + std::log10(m);
        if (v < x_min - 1e-9 || v > x_max + 1e-9) continue;
        t.values.push_back(v);
        t.labels.push_back(exact(m * std::pow(10.0, k)));
      }
    }
    return t;
  };
  auto fits = [&](const LogTicks& t) {
    const int widest = widestText(font, t.labels, px);
    for (std::size_t i = 1; i < t.values.size(); ++i)
      if ((t.values[i] - t.values[i - 1]) * px_per_unit < widest + 12) return false;
    return true;
  };
  LogTicks t = candidates({1, 2, 5}, 1);
  if (fits(t)) return t;
  for (int every = 1; every < 100; every = every == 1 ? 2 : every == 2 ? 5 : every * 2) {
    t = candidates({1}, every);
    if (t.values.size() <= 1 || fits(t)) return t;
  }
  return t;
}

// The y label of a measure's panels: {short, long} (long where it fits).
constexpr const char* kMeasureLabels[kChartMeasures][2] = {
    {"error in \u03c9\u209c [rad/s]", "error in \u03c9\u209c [rad/s]"},
    {"error in \u03c9\u1d63 [rad/s]", "error in \u03c9\u1d63 [rad/s]"},
    {"error in bed height [\u03c3]", "error in bed height (com) [\u03c3]"},
    {"error in azimuth [\u00b0]", "error in contact-zone azimuth [\u00b0]"},
};

const char* measureLabel(ChartMeasure m, bool long_form) {
  return kMeasureLabels[static_cast<int>(m)][long_form ? 1 : 0];
}

constexpr int kRowTitleGap = 6;  // row title to the panels below
const char* kCostLabel = "cost [wall s per simulated s]";

// The largest size up to px (and at least 9) at which `text` fits in
// max_width pixels: a long label gets smaller, never cut.
int fittingPx(const Font& font, const std::string& text, int px, int max_width) {
  while (px > 9 && font.width(text, px) > max_width) --px;
  return px;
}

// Title and subtitle centred over [x0, x1) from the top margin down,
// wrapped at the canvas width as titleTextHeight reserved them.
void drawHeader(Canvas& canvas, const Font& font, const FigureStyle& st, const std::string& title,
                const std::string& subtitle, int x0, int x1) {
  int y = st.margin;
  for (const TitleLine& l : titleLines(font, st, title, subtitle, canvas.width() - 2 * st.margin)) {
    const int w = font.width(l.text, l.px);
    const int x = std::clamp(x0 + (x1 - x0 - w) / 2, st.margin,
                             std::max(st.margin, canvas.width() - st.margin - w));
    font.draw(canvas, x, y + font.ascent(l.px), l.text, l.px, l.colour);
    y += font.ascent(l.px) + font.descent(l.px) + kLineGap;
  }
}

}  // namespace

// ---------------------------------------------------------------- chart API

MarkerShape methodMarker(analysis::Method method) {
  return method == analysis::Method::Dem ? MarkerShape::Square : MarkerShape::Disc;
}

Rgba chartSettingColour(int index) {
  static constexpr std::array<Rgba, 9> palette = {{
      {0, 114, 178, 255},    // blue
      {230, 159, 0, 255},    // orange
      {0, 158, 115, 255},    // bluish green
      {204, 121, 167, 255},  // reddish purple
      {86, 180, 233, 255},   // sky blue
      {120, 80, 40, 255},    // brown
      {95, 60, 160, 255},    // violet
      {110, 120, 20, 255},   // olive
      {0, 95, 95, 255},      // teal
  }};
  const int n = static_cast<int>(palette.size());
  return palette[static_cast<std::size_t>(((index % n) + n) % n)];
}

namespace {

// The magnitude of the measure's one of four values (com height in sigma).
double inMeasure(ChartMeasure m, double sigma, double omega_t, double omega_r, double com_height,
                 double azimuth_deg) {
  const double v[kChartMeasures] = {std::abs(omega_t), std::abs(omega_r),
                                    std::abs(com_height) / sigma, std::abs(azimuth_deg)};
  return v[static_cast<int>(m)];
}

}  // namespace

double chartError(const ChartEntry& e, ChartMeasure m, double sigma) {
  return inMeasure(m, sigma, e.error_omega_t, e.error_omega_r, e.error_com_height,
                   e.error_azimuth_deg);
}

double chartReferenceSe(const ChartEntry& e, ChartMeasure m, double sigma) {
  return inMeasure(m, sigma, e.reference_se_omega_t, e.reference_se_omega_r,
                   e.reference_se_com_height, e.reference_se_azimuth_deg);
}

std::vector<int> paretoFront(const std::vector<double>& cost, const std::vector<double>& error) {
  std::vector<int> order;
  for (std::size_t i = 0; i < cost.size() && i < error.size(); ++i)
    if (std::isfinite(cost[i]) && std::isfinite(error[i])) order.push_back(static_cast<int>(i));
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return cost[a] != cost[b] ? cost[a] < cost[b] : error[a] < error[b];
  });
  // Going up in cost, a point is on the front when its error is below every
  // cheaper (or equally cheap) point's.
  std::vector<int> front;
  double best = std::numeric_limits<double>::infinity();
  for (int i : order)
    if (error[i] < best) front.push_back(i), best = error[i];
  return front;
}

std::string chartRowTitle(const ChartEntry& e) {
  return e.point + " (f = " + exact(e.frequency) + " Hz, \u03b1 = " + exact(e.alpha_deg) +
         "\u00b0)";
}

ChartFigureLayout chartLayout(const std::vector<ChartEntry>& entries, const ChartFigureInfo& info) {
  if (entries.empty()) throw Error("chart figure: no entries");
  if (info.width < 400)
    throw Error("chart figure: width " + std::to_string(info.width) + " is too small");
  if (!(info.sigma > 0)) throw Error("chart figure: sigma must be > 0");
  if (std::none_of(entries.begin(), entries.end(), onCostAxis))
    throw Error("chart figure: no completed entry with a finite cost > 0");
  const Font& font = figureFont();
  const FigureStyle& st = info.style;
  const ChartIndex ix = chartIndex(entries);
  ChartFigureLayout out;
  out.points = ix.points;
  out.settings = ix.settings;
  const int rows = static_cast<int>(ix.points.size());

  // One cost range for every panel, so the columns compare at a glance.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const ChartEntry& e : entries)
    if (onCostAxis(e)) lo = std::min(lo, std::log10(e.cost)), hi = std::max(hi, std::log10(e.cost));
  if (hi - lo < 1) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5, hi = mid + 0.5;
  }
  const double pad = 0.07 * (hi - lo);
  const double x_min = lo - pad, x_max = hi + pad;

  const std::vector<ChartLegendRow> legend =
      chartLegend(entries, ix, anyParetoLine(entries, ix, info.sigma));
  const int legend_w = legendTextWidth(font, st, legendTexts(legend));
  const int legend_h = static_cast<int>(legend.size()) * legendRowHeight(font, st);

  // Panels get a tighter margin than the figure: they sit side by side.
  FigureStyle panel_style = st;
  panel_style.margin = std::max(4, st.margin / 2);
  const int grid_left = st.margin - panel_style.margin;
  const int grid_right = info.width - st.margin - legend_w - kBarGap;
  const int col_w = (grid_right - grid_left) / kChartMeasures;
  if (col_w < 120)
    throw Error("chart figure: width " + std::to_string(info.width) +
                " leaves no room for the panels beside the legend");

  // y ranges: 0 just above the frame so markers at 0 (the reference) show
  // whole; the top a nice value over the finite errors and the band.
  std::vector<std::pair<double, double>> y_range(static_cast<std::size_t>(rows) * kChartMeasures);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < kChartMeasures; ++c) {
      const ChartMeasure m = static_cast<ChartMeasure>(c);
      double top = 0;
      for (const PanelPoint& p : panelPoints(entries, ix, r, m, info.sigma))
        top = std::max(top, p.error);
      const double se = rowReferenceSe(entries, ix, r, m, info.sigma);
      if (std::isfinite(se)) top = std::max(top, 2 * se);
      double y_max = niceRange(0, top, 5, 0.05).second;
      if (!(y_max > 0)) y_max = 1;
      y_range[static_cast<std::size_t>(r) * kChartMeasures + c] = {-0.04 * y_max, y_max};
    }

  // One cost label under the whole grid (narrow panels cannot hold it each).
  auto options = [&](int c, const LogTicks& ticks) {
    PlotLayoutOptions o;
    o.style = panel_style;
    o.x_tick_values = ticks.values;
    o.x_tick_labels = ticks.labels;
    o.y_label = measureLabel(static_cast<ChartMeasure>(c), false);
    return o;
  };
  // Ticks for the plot width a column leaves (decades-only ticks give a
  // first estimate of the decoration).
  const Rect probe{0, 0, col_w, 1000};
  LogTicks ticks = logTicks(x_min, x_max, col_w - 100, font, st.tick_px);
  {
    const auto [y0, y1] = y_range[0];
    const int plot_w =
        col_w - PlotAxes::decoration(probe, x_min, x_max, y0, y1, options(0, ticks)).first;
    ticks = logTicks(x_min, x_max, plot_w, font, st.tick_px);
  }

  const int header_h =
      std::max(titleTextHeight(font, st, info.title, info.subtitle, info.width - 2 * st.margin) -
                   panel_style.margin,
               0);
  const int row_title_h = font.ascent(st.label_px) + font.descent(st.label_px) + kRowTitleGap;
  std::vector<int> dec_h(rows);
  int dec_sum = 0;
  for (int r = 0; r < rows; ++r) {
    const auto [y0, y1] = y_range[static_cast<std::size_t>(r) * kChartMeasures];
    dec_h[r] = PlotAxes::decoration(probe, x_min, x_max, y0, y1, options(0, ticks)).second;
    dec_sum += row_title_h + dec_h[r];
  }
  const int x_label_h = kLabelGap + font.ascent(st.label_px) + font.descent(st.label_px);
  const int bottom_pad = x_label_h + st.margin - panel_style.margin;
  int plot_h;
  if (info.height > 0) {
    plot_h = (info.height - header_h - dec_sum - bottom_pad) / rows;
  } else {
    const auto [y0, y1] = y_range[0];
    const int plot_w =
        col_w - PlotAxes::decoration(probe, x_min, x_max, y0, y1, options(0, ticks)).first;
    plot_h = std::clamp(static_cast<int>(std::lround(0.75 * plot_w)), 150, 420);
    // Taller plots rather than blank space below them when the legend is the
    // taller column (few rows, many settings).
    const int top_dec =
        PlotAxes::layout(probe, x_min, x_max, y0, y1, options(0, ticks)).plot.y - probe.y;
    const int needed = header_h + row_title_h + top_dec + legend_h + st.margin;
    const int fill_h = (needed - header_h - dec_sum - bottom_pad + rows - 1) / rows;
    plot_h = std::max(plot_h, std::min(fill_h, std::min(plot_w, 420)));
  }
  if (plot_h < 40)
    throw Error("chart figure: height " + std::to_string(info.height) +
                " leaves no room for the plots");

  // Areas, then the same left margin down each column so the plots line up.
  std::vector<Rect> areas;
  std::vector<int> row_top;
  int y = header_h;
  for (int r = 0; r < rows; ++r) {
    row_top.push_back(y);
    y += row_title_h;
    for (int c = 0; c < kChartMeasures; ++c)
      areas.push_back({grid_left + c * col_w, y, col_w, dec_h[r] + plot_h});
    y += dec_h[r] + plot_h;
  }
  const int grid_bottom = y + bottom_pad;
  out.x_label_baseline = y + kLabelGap + font.ascent(st.label_px);
  std::vector<int> min_left(kChartMeasures, 0);
  for (int pass = 0; pass < 2; ++pass) {
    out.panels.clear();
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < kChartMeasures; ++c) {
        const std::size_t k = static_cast<std::size_t>(r) * kChartMeasures + c;
        PlotLayoutOptions o = options(c, ticks);
        o.min_left = min_left[c];
        out.panels.push_back(
            PlotAxes::layout(areas[k], x_min, x_max, y_range[k].first, y_range[k].second, o));
      }
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < kChartMeasures; ++c) {
        const std::size_t k = static_cast<std::size_t>(r) * kChartMeasures + c;
        min_left[c] = std::max(min_left[c], out.panels[k].plot.x - areas[k].x);
      }
  }
  // The long axis labels where the plots are tall enough for them.
  for (std::size_t k = 0; k < out.panels.size(); ++k) {
    const ChartMeasure m = static_cast<ChartMeasure>(k % kChartMeasures);
    if (font.width(measureLabel(m, true), st.label_px) <= out.panels[k].plot.h)
      out.panels[k].y_label = measureLabel(m, true);
  }
  for (int r = 0; r < rows; ++r)
    out.row_title_baselines.push_back(row_top[r] + font.ascent(st.label_px));

  const PlotAxes& first = out.panels.front();
  out.legend = {grid_right + kBarGap, first.plot.y, legend_w, legend_h};
  out.width = info.width;
  out.height =
      info.height > 0 ? info.height : std::max(grid_bottom, out.legend.bottom() + st.margin);
  return out;
}

Canvas chartFigure(const std::vector<ChartEntry>& entries, const ChartFigureInfo& info) {
  const ChartFigureLayout layout = chartLayout(entries, info);
  const FigureStyle& st = info.style;
  const Font& font = figureFont();
  const ChartIndex ix = chartIndex(entries);
  Canvas canvas(layout.width, layout.height);
  clearFigure(canvas, st);

  const int rows = static_cast<int>(layout.points.size());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < kChartMeasures; ++c) {
      const ChartMeasure m = static_cast<ChartMeasure>(c);
      const PlotAxes& ax = layout.panel(r, m);
      ClipTo clip(canvas, ax.plot);
      // The reference's own uncertainty: errors inside are as good as exact.
      const double se = rowReferenceSe(entries, ix, r, m, info.sigma);
      if (std::isfinite(se) && se > 0) {
        const int top = static_cast<int>(std::ceil(ax.pixelY(2 * se)));
        const int bottom = static_cast<int>(std::ceil(ax.pixelY(0)));
        fillRect(canvas, {ax.plot.x, top, ax.plot.w, bottom - top}, kReferenceBandColour);
      }
      const std::vector<PanelPoint> pts = panelPoints(entries, ix, r, m, info.sigma);
      const std::vector<PanelPoint> front = paretoOf(pts);
      for (std::size_t k = 1; k < front.size(); ++k)
        drawLine(canvas, ax.pixelX(front[k - 1].x), ax.pixelY(front[k - 1].error),
                 ax.pixelX(front[k].x), ax.pixelY(front[k].error), 1.6, kParetoColour);
      // Settings first, the reference star on top.
      for (const PanelPoint& p : pts) {
        const ChartEntry& e = entries[p.entry];
        if (e.is_reference) continue;
        drawChartMarker(canvas, methodMarker(e.method), ax.pixelX(p.x), ax.pixelY(p.error),
                        chartSettingColour(ix.setting[p.entry]), !e.same_regime, st.background);
      }
      for (const PanelPoint& p : pts)
        if (entries[p.entry].is_reference)
          drawReferenceStar(canvas, ax.pixelX(p.x), ax.pixelY(p.error), st.background);
    }
    for (int c = 0; c < kChartMeasures; ++c) drawPlotAxes(canvas, layout.panel(r, ChartMeasure(c)));
    // The row title: which state point, left-aligned with the figure margin.
    const auto first = std::find_if(entries.begin(), entries.end(), [&](const ChartEntry& e) {
      return e.point == layout.points[r];
    });
    const std::string title = chartRowTitle(*first);
    const int title_px =
        fittingPx(font, title, st.label_px, layout.panels.back().plot.right() - st.margin);
    font.draw(canvas, st.margin, layout.row_title_baselines[r], title, title_px, st.text);
  }
  const int grid_x0 = layout.panels.front().plot.x, grid_x1 = layout.panels.back().plot.right();
  drawHeader(canvas, font, st, info.title, info.subtitle, grid_x0, grid_x1);
  font.draw(canvas, (grid_x0 + grid_x1 - font.width(kCostLabel, st.label_px)) / 2,
            layout.x_label_baseline, kCostLabel, st.label_px, st.text);

  const std::vector<ChartLegendRow> legend =
      chartLegend(entries, ix, anyParetoLine(entries, ix, info.sigma));
  LegendCursor lc{font, st, layout.legend.x, layout.legend.y};
  for (const ChartLegendRow& row : legend) {
    const double cx = lc.symbolX(), cy = lc.centreY();
    switch (row.kind) {
      case ChartLegendRow::Reference:
        fillMarker(canvas, MarkerShape::Star, cx, cy, kMarkerR,
                   row.greyed ? kGreyed : kReferenceInk);
        break;
      case ChartLegendRow::Setting:
        drawChartMarker(canvas, row.shape, cx, cy,
                        row.greyed ? kGreyed : chartSettingColour(row.setting), false,
                        st.background);
        break;
      case ChartLegendRow::Failed:
        drawX(canvas, cx - 4, cy - 4, cx + 4, cy + 4, kGreyed, 1.6);
        break;
      case ChartLegendRow::Band:
        fillRect(canvas, lc.swatch(28, 17), kReferenceBandColour);
        break;
      case ChartLegendRow::Differs:
        drawChartMarker(canvas, MarkerShape::Disc, cx, cy, st.background, true, st.background);
        break;
      case ChartLegendRow::Pareto:
        lc.line(canvas, 15, 1.6, kParetoColour);
        break;
    }
    const bool grey = row.greyed || row.kind == ChartLegendRow::Failed;
    lc.text(canvas, row.text, grey ? kGreyed : st.text);
  }
  return canvas;
}

// ---------------------------------------------------------------- stability map

namespace {

struct FailureStyle {
  FailureKind kind;
  const char* code;  // when the kind itself does not fit
  Rgba fill;
};

constexpr FailureStyle kFailureStyles[] = {
    {FailureKind::Storm, "stm", {200, 30, 30, 255}},
    {FailureKind::Overlap, "ovl", {232, 90, 64, 255}},
    {FailureKind::Energy, "enrg", {150, 20, 60, 255}},
    {FailureKind::Escape, "esc", {238, 118, 98, 255}},
    {FailureKind::Nan, "nan", {120, 0, 25, 255}},
};
constexpr Rgba kOtherFailure{214, 62, 50, 255};
const Rgba kMissingOutline{210, 210, 210, 255};
const Rgba kHeaderBand{236, 236, 236, 255};

const FailureStyle* failureStyle(std::optional<FailureKind> kind) {
  for (const FailureStyle& f : kFailureStyles)
    if (kind == f.kind) return &f;
  return nullptr;
}

// Dark text on light fills, white on dark ones.
Rgba textOn(Rgba fill) {
  const double luminance = 0.299 * fill.r + 0.587 * fill.g + 0.114 * fill.b;
  return luminance > 150 ? Rgba{20, 20, 20, 255} : Rgba{255, 255, 255, 255};
}

std::string methodTitle(analysis::Method method) {
  if (method == analysis::Method::Dem) return "DEM";
  return std::string(analysis::nameOf(method));
}

struct StabilityLegendRow {
  std::optional<StabilityStatus> status;  // none: not run
  std::optional<FailureKind> kind;
  std::string text;
};

std::vector<StabilityLegendRow> stabilityLegend(const std::vector<StabilityCell>& cells,
                                                bool any_missing) {
  std::vector<StabilityLegendRow> rows = {
      {StabilityStatus::Valid, std::nullopt, "valid"},
      {StabilityStatus::Slow, std::nullopt, "slow (over the cost limit)"}};
  std::vector<std::optional<FailureKind>> kinds;
  for (const StabilityCell& c : cells)
    if (c.status == StabilityStatus::Failed &&
        std::find(kinds.begin(), kinds.end(), c.failure_kind) == kinds.end())
      kinds.push_back(c.failure_kind);
  for (const std::optional<FailureKind>& k : kinds)
    rows.push_back(
        {StabilityStatus::Failed, k, "failed: " + std::string(k ? nameOf(*k) : "unknown")});
  if (any_missing) rows.push_back({std::nullopt, std::nullopt, "not run"});
  return rows;
}

// Whether a setting's row lacks a cell at some frequency.
bool anyMissing(const StabilityMapLayout& l) {
  for (std::size_t r = 0; r < l.rows.size(); ++r)
    for (std::size_t c = 0; c < l.frequencies.size(); ++c)
      if (!l.rows[r].header() && l.cellIndex(static_cast<int>(r), static_cast<int>(c)) < 0)
        return true;
  return false;
}

int cellTextPx(const FigureStyle& st, int row_px) {
  return std::max(9, std::min(row_px - 12, st.tick_px - 2));
}

}  // namespace

Rgba stabilityColour(std::optional<StabilityStatus> status,
                     std::optional<FailureKind> failure_kind) {
  if (!status) return {255, 255, 255, 255};
  switch (*status) {
    case StabilityStatus::Valid:
      return {111, 189, 104, 255};
    case StabilityStatus::Slow:
      return {245, 176, 45, 255};
    case StabilityStatus::Failed:
      if (const FailureStyle* f = failureStyle(failure_kind)) return f->fill;
      return kOtherFailure;
  }
  return {255, 255, 255, 255};
}

std::string failureCode(const Font& font, std::optional<FailureKind> kind, int px, int max_width) {
  std::vector<std::string> candidates;
  if (!kind) {
    candidates = {"failed", "fail", "f"};
  } else {
    const std::string name(nameOf(*kind));
    candidates.push_back(name);
    if (const FailureStyle* f = failureStyle(kind))
      candidates.push_back(f->code);
    else
      candidates.push_back(name.substr(0, 3));
    candidates.push_back(name.substr(0, 1));
  }
  for (const std::string& c : candidates)
    if (font.width(c, px) <= max_width) return c;
  return "";
}

Rect StabilityMapLayout::cell(int row, int column) const {
  const double y = static_cast<double>(rows.size()) - 1 - row;
  if (rows[static_cast<std::size_t>(row)].header())
    return cellPixels(axes, -0.5, frequencies.size() - 0.5, y - 0.5, y + 0.5);
  return cellPixels(axes, column - 0.5, column + 0.5, y - 0.5, y + 0.5);
}

int StabilityMapLayout::rowOf(analysis::Method method, const std::string& setting) const {
  for (std::size_t r = 0; r < rows.size(); ++r)
    if (!rows[r].header() && rows[r].method == method && rows[r].setting == setting)
      return static_cast<int>(r);
  return -1;
}

StabilityMapLayout stabilityLayout(const std::vector<StabilityCell>& cells,
                                   const StabilityMapInfo& info) {
  if (cells.empty()) throw Error("stability map: no cells");
  if (info.width < 300)
    throw Error("stability map: width " + std::to_string(info.width) + " is too small");
  const Font& font = figureFont();
  const FigureStyle& st = info.style;
  StabilityMapLayout out;

  std::vector<double> fs;
  for (const StabilityCell& c : cells) {
    if (!std::isfinite(c.frequency))
      throw Error("stability map: a cell has a non-finite frequency (" + c.setting + ")");
    fs.push_back(c.frequency);
  }
  out.frequencies = distinctValues(fs, 1e-9);
  // Methods in order of first appearance, each with its settings.
  std::vector<analysis::Method> methods;
  std::vector<std::vector<std::string>> settings;
  for (const StabilityCell& c : cells) {
    const int m = indexIn(methods, c.method);
    if (settings.size() < methods.size()) settings.emplace_back();
    indexIn(settings[m], c.setting);
  }
  for (std::size_t m = 0; m < methods.size(); ++m) {
    out.rows.push_back({methods[m], ""});
    for (const std::string& s : settings[m]) out.rows.push_back({methods[m], s});
  }
  const int nr = static_cast<int>(out.rows.size());
  const int nc = static_cast<int>(out.frequencies.size());
  out.cell_index.assign(static_cast<std::size_t>(nr) * nc, -1);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int r = out.rowOf(cells[i].method, cells[i].setting);
    const int c = groupIndex(out.frequencies, cells[i].frequency);
    out.cell_index[static_cast<std::size_t>(r) * nc + c] = static_cast<int>(i);
  }

  const std::vector<StabilityLegendRow> legend = stabilityLegend(cells, anyMissing(out));
  std::vector<std::string> legend_texts;
  for (const StabilityLegendRow& l : legend) legend_texts.push_back(l.text);

  PlotLayoutOptions o;
  o.title = info.title, o.subtitle = info.subtitle, o.style = st;
  o.x_label = "frequency f [Hz]";
  o.right_reserve = legendTextWidth(font, st, legend_texts);
  for (int c = 0; c < nc; ++c) o.x_tick_values.push_back(c);
  for (int r = 0; r < nr; ++r)
    if (!out.rows[r].header()) {
      o.y_tick_values.push_back(nr - 1 - r);
      o.y_tick_labels.push_back(out.rows[r].setting);
    }
  // PlotAxes wants ascending ticks; the rows run top-down.
  std::reverse(o.y_tick_values.begin(), o.y_tick_values.end());
  std::reverse(o.y_tick_labels.begin(), o.y_tick_labels.end());
  const double x0 = -0.5, x1 = nc - 0.5, y0 = -0.5, y1 = nr - 0.5;
  const Rect probe{0, 0, info.width, 4000};
  o.x_tick_labels = thinnedLabels(font, out.frequencies, 1e9, st.tick_px, false);
  const int dec_w0 = PlotAxes::decoration(probe, x0, x1, y0, y1, o).first;
  o.x_tick_labels =
      thinnedLabels(font, out.frequencies, double(info.width - dec_w0) / nc, st.tick_px, false);
  const auto [dec_w, dec_h] = PlotAxes::decoration(probe, x0, x1, y0, y1, o);
  if (info.width - dec_w < 16 * nc)
    throw Error("stability map: width " + std::to_string(info.width) + " leaves no room for " +
                std::to_string(nc) + " columns");
  int row_px = std::max(1, info.row_px);
  if (info.height > 0) row_px = (info.height - dec_h) / nr;
  if (row_px < 12)
    throw Error("stability map: height " + std::to_string(info.height) +
                " leaves no room for the rows");
  const int area_h = dec_h + nr * row_px;
  out.axes = PlotAxes::layout({0, 0, info.width, area_h}, x0, x1, y0, y1, o);
  out.legend = out.axes.reserved;
  out.legend.h = static_cast<int>(legend.size()) * legendRowHeight(font, st);
  out.width = info.width;
  out.height = info.height > 0 ? info.height : std::max(area_h, out.legend.bottom() + st.margin);
  return out;
}

Canvas stabilityMap(const std::vector<StabilityCell>& cells, const StabilityMapInfo& info) {
  const StabilityMapLayout layout = stabilityLayout(cells, info);
  const FigureStyle& st = info.style;
  const Font& font = figureFont();
  const PlotAxes& ax = layout.axes;
  Canvas canvas(layout.width, layout.height);
  clearFigure(canvas, st);
  const int nr = static_cast<int>(layout.rows.size());
  const int nc = static_cast<int>(layout.frequencies.size());
  const int px = cellTextPx(st, ax.plot.h / std::max(1, nr));

  for (int r = 0; r < nr; ++r) {
    const StabilityRow& row = layout.rows[r];
    if (row.header()) {
      // The method's group starts here.
      const Rect band = layout.cell(r, 0);
      fillRect(canvas, {band.x, band.y + 1, band.w, band.h - 2}, kHeaderBand);
      const std::string t = methodTitle(row.method);
      const int t_px = fittingPx(font, t, st.tick_px, band.w - 12);
      font.draw(canvas, band.x + 8, centredBaseline(font, band.y, band.h, t_px), t, t_px, st.text);
      continue;
    }
    for (int c = 0; c < nc; ++c) {
      const Rect cell = layout.cell(r, c);
      // A white gap between cells keeps neighbours of one colour apart.
      const Rect inner{cell.x + 1, cell.y + 1, cell.w - 2, cell.h - 2};
      const int k = layout.cellIndex(r, c);
      if (k < 0) {
        strokeRect(canvas, inner, 1, kMissingOutline);
        continue;
      }
      const StabilityStatus status = cells[k].status;
      const Rgba fill = stabilityColour(status, cells[k].failure_kind);
      fillRect(canvas, inner, fill);
      if (status != StabilityStatus::Failed) continue;
      const std::string code = failureCode(font, cells[k].failure_kind, px, inner.w - 6);
      if (code.empty()) continue;
      font.draw(canvas, inner.x + (inner.w - font.width(code, px)) / 2,
                centredBaseline(font, inner.y, inner.h, px), code, px, textOn(fill));
    }
  }
  drawPlotAxes(canvas, ax);

  LegendCursor lc{font, st, layout.legend.x, layout.legend.y};
  for (const StabilityLegendRow& l : stabilityLegend(cells, anyMissing(layout))) {
    const Rect sw = lc.swatch(40, 19);
    const Rgba fill = stabilityColour(l.status, l.kind);
    fillRect(canvas, sw, fill);
    if (!l.status) strokeRect(canvas, sw, 1, kMissingOutline);
    if (l.status == StabilityStatus::Failed) {
      const int lpx = std::max(9, st.tick_px - 5);
      const std::string code = failureCode(font, l.kind, lpx, sw.w - 4);
      font.draw(canvas, sw.x + (sw.w - font.width(code, lpx)) / 2,
                centredBaseline(font, sw.y, sw.h, lpx), code, lpx, textOn(fill));
    }
    lc.text(canvas, l.text);
  }
  return canvas;
}

}  // namespace panflow::figures
