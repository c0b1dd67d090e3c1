// Figures of a sweep over the forcing plane (see sweep_figures.hpp; model.md
// M5: omega_t and omega_r against alpha, the phase diagram of regimes).
#include "panflow/figures/sweep_figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "figure_internal.hpp"
#include "panflow/analysis/colour_maps.hpp"
#include "panflow/analysis/contours.hpp"
#include "panflow/core/error.hpp"

namespace panflow::figures {

using namespace detail;
using analysis::StatePointResult;

// ---------------------------------------------------------------- classes

RegimeClass regimeClass(const StatePointResult& p) {
  using analysis::Regime;
  if (p.status != analysis::RunStatus::Completed) return RegimeClass::Failed;
  if (!p.regime) return RegimeClass::NotClassified;
  switch (*p.regime) {
    case Regime::Heap:
      return RegimeClass::Heap;
    case Regime::Gas:
      return RegimeClass::Gas;
    case Regime::TwoRoll:
      return RegimeClass::TwoRoll;
    case Regime::Borderline:
      return RegimeClass::Borderline;
    case Regime::Toroidal:
      if (p.radial == analysis::Radial::Inward) return RegimeClass::ToroidalInward;
      if (p.radial == analysis::Radial::Outward) return RegimeClass::ToroidalOutward;
      return RegimeClass::ToroidalUnclear;
  }
  return RegimeClass::Failed;
}

namespace {

struct RegimeLook {
  Rgba fill, ink;
  const char* short_label;
  const char* legend_name;
};

// Indexed by RegimeClass.
constexpr RegimeLook kRegimeLooks[] = {
    {{238, 220, 178, 255}, {166, 124, 42, 255}, "H", "heap"},
    {{189, 214, 240, 255}, {33, 102, 172, 255}, "T-in", "toroidal, radial inward"},
    {{250, 196, 170, 255}, {196, 72, 32, 255}, "T-out", "toroidal, radial outward"},
    {{221, 204, 236, 255}, {118, 72, 156, 255}, "T", "toroidal, radial unclear"},
    {{200, 232, 196, 255}, {46, 132, 62, 255}, "G", "gas"},
    {{184, 230, 228, 255}, {16, 120, 128, 255}, "2R", "two counter-rotating rolls"},
    {{246, 238, 160, 255}, {150, 128, 20, 255}, "?", "borderline (tests undecided)"},
    {{246, 246, 246, 255}, {92, 112, 140, 255}, "n/c", "not classified (run too short)"},
    {{222, 222, 222, 255}, {110, 110, 110, 255}, "fail", "failed"},
};

static_assert(std::size(kRegimeLooks) == static_cast<std::size_t>(RegimeClass::Failed) + 1);

const RegimeLook& lookOf(RegimeClass c) {
  return kRegimeLooks[static_cast<std::size_t>(c)];
}

}  // namespace

Rgba regimeFill(RegimeClass c) {
  return lookOf(c).fill;
}
Rgba regimeInk(RegimeClass c) {
  return lookOf(c).ink;
}
const char* regimeShortLabel(RegimeClass c) {
  return lookOf(c).short_label;
}
const char* regimeLegendName(RegimeClass c) {
  return lookOf(c).legend_name;
}

// ---------------------------------------------------------------- grid

namespace {

constexpr RegimeClass kAllClasses[] = {RegimeClass::Heap,
                                       RegimeClass::ToroidalInward,
                                       RegimeClass::ToroidalOutward,
                                       RegimeClass::ToroidalUnclear,
                                       RegimeClass::Gas,
                                       RegimeClass::TwoRoll,
                                       RegimeClass::Borderline,
                                       RegimeClass::NotClassified,
                                       RegimeClass::Failed};

bool completed(const StatePointResult& p) {
  return p.status == analysis::RunStatus::Completed;
}

// Completed and classified: its tangential direction is known.
bool classified(const StatePointResult& p) {
  return completed(p) && p.regime.has_value();
}

// The classes of the points, in enum order.
std::vector<RegimeClass> classesPresent(const std::vector<StatePointResult>& points) {
  std::set<RegimeClass> present;
  for (const StatePointResult& p : points) present.insert(regimeClass(p));
  std::vector<RegimeClass> out;
  for (RegimeClass c : kAllClasses)
    if (present.count(c)) out.push_back(c);
  return out;
}

std::vector<std::string> legendNames(const std::vector<RegimeClass>& classes) {
  std::vector<std::string> t;
  for (RegimeClass c : classes) t.push_back(regimeLegendName(c));
  return t;
}

}  // namespace

SweepGrid sweepGrid(const std::vector<StatePointResult>& points, double tol) {
  std::vector<double> fs, as;
  for (const StatePointResult& p : points) {
    if (!std::isfinite(p.frequency) || !std::isfinite(p.alpha_deg))
      throw Error("sweep figure: a state point has a non-finite f or alpha (f = " +
                  format("%g", p.frequency) + " Hz, alpha = " + format("%g", p.alpha_deg) + ")");
    fs.push_back(p.frequency), as.push_back(p.alpha_deg);
  }
  SweepGrid g;
  g.frequencies = distinctValues(fs, tol);
  g.alphas = distinctValues(as, tol);
  g.node_point.assign(g.frequencies.size() * g.alphas.size(), -1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int fi = groupIndex(g.frequencies, points[i].frequency);
    const int ai = groupIndex(g.alphas, points[i].alpha_deg);
    g.frequency_index.push_back(fi), g.alpha_index.push_back(ai);
    int& node = g.node_point[static_cast<std::size_t>(ai) + g.alphas.size() * fi];
    // A completed point is not replaced by a failed repeat.
    if (node < 0 || completed(points[i]) || !completed(points[node])) node = static_cast<int>(i);
  }
  return g;
}

std::vector<double> cellEdges(const std::vector<double>& v, double full_min, double full_max) {
  if (v.empty()) return {};
  if (v.size() == 1) return {std::min(full_min, v[0]), std::max(full_max, v[0])};
  std::vector<double> e;
  e.push_back(v[0] - 0.5 * (v[1] - v[0]));
  for (std::size_t i = 1; i < v.size(); ++i) e.push_back(0.5 * (v[i - 1] + v[i]));
  e.push_back(v.back() + 0.5 * (v.back() - v[v.size() - 2]));
  return e;
}

std::vector<double> gridEdges(const std::vector<double>& v, double single_half_width) {
  if (v.empty()) return {};
  if (v.size() == 1) return {v[0] - single_half_width, v[0] + single_half_width};
  std::vector<double> e{v.front()};
  for (std::size_t i = 1; i < v.size(); ++i) e.push_back(0.5 * (v[i - 1] + v[i]));
  e.push_back(v.back());
  return e;
}

bool isBorderline(const StatePointResult& p) {
  return p.status == analysis::RunStatus::Completed && p.regime && std::abs(p.confidence) < 2;
}

// ---------------------------------------------------------------- shared pieces

namespace {

std::string frequencyText(double f) {
  return "f = " + exact(f) + " Hz";
}

// The width is used by every figure except an atlas with a fixed cell size.
void checkWidth(const SweepFigureInfo& info, const char* what) {
  if (info.width < 200)
    throw Error(std::string("sweep ") + what + ": width " + std::to_string(info.width) +
                " is too small");
}

// Alpha ticks every 45 degrees when they are at least 70 px apart, else 90.
double alphaTickStep(int plot_px, double alpha_range) {
  return plot_px * 45.0 / std::max(alpha_range, 1.0) >= 70 ? 45 : 90;
}

// ---------------------------------------------------------------- circulation

struct Series {
  double frequency;
  Rgba colour;
  std::vector<const StatePointResult*> points;  // completed, by alpha
};

std::vector<Series> circulationSeries(const std::vector<StatePointResult>& points,
                                      const SweepGrid& g, const SweepFigureInfo& info) {
  std::vector<Series> series;
  const int n = static_cast<int>(g.frequencies.size());
  const double f_min = g.frequencies.empty() ? 0 : g.frequencies.front();
  const double f_max = g.frequencies.empty() ? 0 : g.frequencies.back();
  for (int fi = 0; fi < n; ++fi) {
    Series s{g.frequencies[fi], seriesColour(g.frequencies[fi], fi, n, f_min, f_max, info), {}};
    for (std::size_t i = 0; i < points.size(); ++i)
      if (g.frequency_index[i] == fi && completed(points[i])) s.points.push_back(&points[i]);
    std::stable_sort(s.points.begin(), s.points.end(),
                     [](const StatePointResult* a, const StatePointResult* b) {
                       return a->alpha_deg < b->alpha_deg;
                     });
    if (!s.points.empty()) series.push_back(std::move(s));
  }
  return series;
}

std::pair<double, double> circulationRange(const std::vector<StatePointResult>& points,
                                           bool tangential) {
  double lo = 0, hi = 0;  // 0 always shown
  for (const StatePointResult& p : points) {
    if (!completed(p)) continue;
    const double m = tangential ? p.omega_t : p.omega_r;
    double se = tangential ? p.omega_t_se : p.omega_r_se;
    if (!std::isfinite(m)) continue;
    if (!std::isfinite(se)) se = 0;
    lo = std::min(lo, m - std::abs(se)), hi = std::max(hi, m + std::abs(se));
  }
  return niceRange(lo, hi, 6, 0.05);
}

bool circulationColourBar(const SweepGrid& g, const SweepFigureInfo& info) {
  return static_cast<int>(g.frequencies.size()) > std::max(1, info.max_legend_series);
}

const char* kColourBarLabel = "frequency f [Hz]";

// The grid's alpha step: the smallest difference of neighbouring alphas
// (NaN for fewer than two).
double alphaStep(const std::vector<double>& alphas) {
  double step = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 1; i < alphas.size(); ++i)
    if (!(alphas[i] - alphas[i - 1] >= step)) step = alphas[i] - alphas[i - 1];
  return step;
}

bool sameStep(double difference, double step) {
  return std::abs(difference - step) <= 1e-6 * std::max(step, 1.0);
}

}  // namespace

Rgba seriesColour(double frequency, int fi, int n, double f_min, double f_max,
                  const SweepFigureInfo& info) {
  if (n <= 6) {
    // Okabe & Ito without the yellow, which is too faint on white.
    static constexpr int order[] = {4, 5, 2, 6, 0, 1};
    return analysis::bandColour(order[std::clamp(fi, 0, 5)]);
  }
  const double t = f_max > f_min ? (frequency - f_min) / (f_max - f_min) : 0;
  // Above the legend limit the colour bar shows the whole map; below it the
  // pale top end is left out.
  return analysis::colourMap("viridis", n > std::max(1, info.max_legend_series) ? t : 0.9 * t);
}

SweepFigureLayout circulationLayout(const std::vector<StatePointResult>& points,
                                    const SweepFigureInfo& info) {
  checkWidth(info, "circulation figure");
  SweepFigureLayout out;
  out.grid = sweepGrid(points);
  const SweepGrid& g = out.grid;
  if (std::none_of(points.begin(), points.end(), completed))
    throw Error("sweep circulation figure: no completed state point");
  const Font& font = figureFont();
  const FigureStyle& st = info.style;

  double x_min = info.alpha_min, x_max = info.alpha_max;
  for (const StatePointResult& p : points)
    if (completed(p)) x_min = std::min(x_min, p.alpha_deg), x_max = std::max(x_max, p.alpha_deg);
  const auto [t_lo, t_hi] = circulationRange(points, true);
  const auto [r_lo, r_hi] = circulationRange(points, false);

  // The legend (or colour bar) sets the room right of the plots.
  const bool bar = circulationColourBar(g, info);
  int reserve;
  if (bar) {
    const Rect probe{0, 0, kBarWidth, 400};
    reserve = colourBarFootprint(font, probe, g.frequencies.front(), g.frequencies.back(),
                                 kColourBarLabel, 6, barStyle(st))
                  .right();
  } else {
    std::vector<std::string> texts;
    for (double f : g.frequencies) texts.push_back(frequencyText(f));
    reserve = legendTextWidth(font, st, texts);
  }

  PlotLayoutOptions top, bottom;
  top.title = info.title, top.subtitle = info.subtitle;
  top.y_label = "\u03c9\u209c, period-averaged [rad/s]";
  bottom.y_label = "\u03c9\u1d63, period-averaged [rad/s]";
  bottom.x_label = "phase shift \u03b1 [\u00b0]";
  for (PlotLayoutOptions* o : {&top, &bottom}) {
    o->style = st;
    o->right_reserve = reserve;
    o->x_tick_step = alphaTickStep(info.width - 2 * reserve, x_max - x_min);
  }

  // Panel heights: decoration plus equal plots.
  const int w = info.width;
  const int top_dec = PlotAxes::decoration({0, 0, w, 1000}, x_min, x_max, t_lo, t_hi, top).second;
  const int bottom_dec =
      PlotAxes::decoration({0, 0, w, 1000}, x_min, x_max, r_lo, r_hi, bottom).second;
  int plot_h;
  if (info.height > 0)
    plot_h = (info.height - top_dec - bottom_dec) / 2;
  else
    plot_h = std::max(120, static_cast<int>(std::lround(0.3 * w)));
  if (plot_h < 16)
    throw Error("sweep circulation figure: height " + std::to_string(info.height) +
                " leaves no room for the plots");
  out.width = w;
  out.height = info.height > 0 ? info.height : top_dec + bottom_dec + 2 * plot_h;
  const Rect top_area{0, 0, w, top_dec + plot_h};
  const Rect bottom_area{0, top_area.h, w, out.height - top_area.h};
  // Line up the two plots: both get the larger left margin.
  PlotAxes a = PlotAxes::layout(top_area, x_min, x_max, t_lo, t_hi, top);
  PlotAxes b = PlotAxes::layout(bottom_area, x_min, x_max, r_lo, r_hi, bottom);
  top.min_left = bottom.min_left = std::max(a.plot.x - top_area.x, b.plot.x - bottom_area.x);
  a = PlotAxes::layout(top_area, x_min, x_max, t_lo, t_hi, top);
  b = PlotAxes::layout(bottom_area, x_min, x_max, r_lo, r_hi, bottom);
  out.panels = {a, b};
  if (bar)
    out.legend = {a.reserved.x, a.plot.y, kBarWidth, b.plot.bottom() - a.plot.y};
  else
    out.legend = a.reserved;
  return out;
}

Canvas circulationFigure(const std::vector<StatePointResult>& points, const SweepFigureInfo& info) {
  const SweepFigureLayout layout = circulationLayout(points, info);
  const FigureStyle& st = info.style;
  const Font& font = figureFont();
  Canvas canvas(layout.width, layout.height);
  clearFigure(canvas, st);
  const std::vector<Series> series = circulationSeries(points, layout.grid, info);

  const double line_px = 2.2, bar_px = 1.6, cap_half = 4.5, marker_r = 5.0;
  for (int panel = 0; panel < 2; ++panel) {
    const PlotAxes& ax = layout.panels[panel];
    const bool tangential = panel == 0;
    auto mean = [&](const StatePointResult* p) { return tangential ? p->omega_t : p->omega_r; };
    auto se = [&](const StatePointResult* p) {
      const double s = tangential ? p->omega_t_se : p->omega_r_se;
      return std::isfinite(s) ? std::abs(s) : 0.0;
    };
    ClipTo clip(canvas, ax.plot);
    // Dashed zero line under the data.
    const double y0 = ax.pixelY(0);
    for (double x = ax.plot.x; x < ax.plot.right(); x += 14)
      drawLine(canvas, x, y0, std::min<double>(x + 7, ax.plot.right()), y0, 1.2,
               Rgba{150, 150, 150, 255});
    // A line joins neighbours one grid step apart only: a missing, failed or
    // non-finite point leaves a gap. Where the grid closes the circle (its
    // last alpha one step short of the first plus 360 degrees) the line runs
    // on from the last point to the first, across the edges of the plot.
    const std::vector<double>& alphas = layout.grid.alphas;
    const double step = alphaStep(alphas);
    const bool closes = alphas.size() > 2 && alphas.back() - alphas.front() < 360 &&
                        sameStep(alphas.front() + 360 - alphas.back(), step);
    auto join = [&](const Series& s, const StatePointResult* a, double a_alpha,
                    const StatePointResult* b, double b_alpha) {
      drawLine(canvas, ax.pixelX(a_alpha), ax.pixelY(mean(a)), ax.pixelX(b_alpha),
               ax.pixelY(mean(b)), line_px, s.colour);
    };
    for (const Series& s : series) {
      const StatePointResult* prev = nullptr;
      for (const StatePointResult* p : s.points) {
        if (!std::isfinite(mean(p))) {
          prev = nullptr;
          continue;
        }
        if (prev && sameStep(p->alpha_deg - prev->alpha_deg, step))
          join(s, prev, prev->alpha_deg, p, p->alpha_deg);
        prev = p;
      }
      const StatePointResult* first = s.points.front();
      const StatePointResult* last = s.points.back();
      if (closes && first != last && std::isfinite(mean(first)) && std::isfinite(mean(last)) &&
          sameStep(first->alpha_deg + 360 - last->alpha_deg, step)) {
        join(s, last, last->alpha_deg, first, first->alpha_deg + 360);
        join(s, last, last->alpha_deg - 360, first, first->alpha_deg);
      }
    }
    for (const Series& s : series)
      for (const StatePointResult* p : s.points) {
        if (!std::isfinite(mean(p)) || !(se(p) > 0)) continue;
        // On a pixel centre: a crisp bar.
        const double x = std::round(ax.pixelX(p->alpha_deg));
        const double lo = ax.pixelY(mean(p) - se(p)), hi = ax.pixelY(mean(p) + se(p));
        drawLine(canvas, x, lo, x, hi, bar_px, s.colour);
        drawLine(canvas, x - cap_half, lo, x + cap_half, lo, bar_px, s.colour);
        drawLine(canvas, x - cap_half, hi, x + cap_half, hi, bar_px, s.colour);
      }
    for (const Series& s : series)
      for (const StatePointResult* p : s.points) {
        if (!std::isfinite(mean(p))) continue;
        const double x = ax.pixelX(p->alpha_deg), y = ax.pixelY(mean(p));
        // A white ring keeps overlapping markers apart.
        strokeRing(canvas, x, y, marker_r + 0.9, 1.8, st.background);
        fillDisc(canvas, x, y, marker_r, s.colour);
      }
  }
  for (const PlotAxes& ax : layout.panels) drawPlotAxes(canvas, ax);

  if (circulationColourBar(layout.grid, info)) {
    const std::vector<double>& fs = layout.grid.frequencies;
    drawColourBar(canvas, font, layout.legend, "viridis", fs.front(), fs.back(), kColourBarLabel, 6,
                  barStyle(st));
  } else {
    LegendCursor lc{font, st, layout.legend.x, layout.legend.y};
    for (const Series& s : series) {
      lc.line(canvas, 14, line_px, s.colour);
      fillDisc(canvas, lc.symbolX(), lc.centreY(), marker_r, s.colour);
      lc.text(canvas, frequencyText(s.frequency));
    }
  }
  return canvas;
}

// ---------------------------------------------------------------- phase diagram

namespace {

using analysis::Tangential;

Tangential tangentialOf(const StatePointResult& p) {
  return p.tangential.value_or(Tangential::None);
}

const Rgba kMarkerInk{25, 25, 25, 255};
const Rgba kZeroLine{20, 20, 20, 255};
const Rgba kFailedX{125, 125, 125, 255};
constexpr double kZeroLinePx = 3.6;
const char* const kBorderlineLegend = "borderline call (|confidence| < 2)";
const Rgba kHatch{40, 40, 40, 110};

// A grid of dots over r in the not-classified ink: no call was made (told
// apart from a failure's X and from an empty node's white).
void drawNotClassifiedDots(Canvas& canvas, const Rect& r) {
  ClipTo clip(canvas, r);
  const Rgba ink = regimeInk(RegimeClass::NotClassified);
  for (int y = r.y + 4; y < r.bottom(); y += 8)
    for (int x = r.x + 4 + (((y - r.y) / 8) % 2) * 4; x < r.right(); x += 8)
      fillDisc(canvas, x, y, 1.3, ink);
}

// Diagonal hatching over r: the cell's class is a borderline call.
void drawHatch(Canvas& canvas, const Rect& r) {
  ClipTo clip(canvas, r);
  for (int d = -r.h; d < r.w; d += 7)
    drawLine(canvas, r.x + d, r.bottom(), r.x + d + r.h, r.y, 1.2, kHatch);
}

void drawTangentialMarker(Canvas& canvas, double x, double y, Tangential t, Rgba background) {
  switch (t) {
    case Tangential::With:
      fillDisc(canvas, x, y, 7.5, background);
      fillDisc(canvas, x, y, 5.8, kMarkerInk);
      break;
    case Tangential::Against:
      fillDisc(canvas, x, y, 7.5, background);
      strokeRing(canvas, x, y, 5.0, 2.2, kMarkerInk);
      break;
    case Tangential::None:
      fillDisc(canvas, x, y, 3.8, background);
      fillDisc(canvas, x, y, 2.4, kMarkerInk);
      break;
  }
}

const char* tangentialLegend(Tangential t) {
  switch (t) {
    case Tangential::With:
      return "\u03c9\u209c with the pan's rotation";
    case Tangential::Against:
      return "\u03c9\u209c against the pan's rotation";
    case Tangential::None:
      break;
  }
  return "\u03c9\u209c not significant";
}

// Coordinates of the contour nodes along one axis: the grid values, or the
// two cell edges when there is one value (so a sign change still gives a
// line across the strip).
std::vector<double> nodeCoordinates(const std::vector<double>& values,
                                    const std::vector<double>& edges) {
  if (values.size() == 1) return edges;
  return values;
}

double alongNodes(const std::vector<double>& nodes, double u) {
  const int n = static_cast<int>(nodes.size());
  const int i = std::clamp(static_cast<int>(std::floor(u)), 0, n - 2);
  const double t = u - i;
  return nodes[i] + t * (nodes[i + 1] - nodes[i]);
}

// The omega_t = 0 line in (alpha, f) data coordinates.
std::vector<analysis::Segment> zeroTangentialLine(const std::vector<StatePointResult>& points,
                                                  const SweepFigureLayout& l) {
  const SweepGrid& g = l.grid;
  const std::vector<double> xs = nodeCoordinates(g.alphas, l.x_edges);
  const std::vector<double> ys = nodeCoordinates(g.frequencies, l.y_edges);
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
  if (nx < 2 || ny < 2) return {};
  std::vector<double> nodes(static_cast<std::size_t>(nx) * ny,
                            std::numeric_limits<double>::quiet_NaN());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int fi = g.frequencies.size() == 1 ? 0 : j;
      const int ai = g.alphas.size() == 1 ? 0 : i;
      const int k = g.pointAt(fi, ai);
      if (k >= 0 && completed(points[k]) && std::isfinite(points[k].omega_t))
        nodes[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j] = points[k].omega_t;
    }
  // Index space (unit spacing) mapped piecewise-linearly onto the values:
  // the same as interpolating along each edge in data space, for any spacing.
  std::vector<analysis::Segment> segs = analysis::contourSegments(nodes, nx, ny, 0, 0, 1, 1, 0.0);
  for (analysis::Segment& s : segs)
    for (analysis::Point2* q : {&s.a, &s.b}) *q = {alongNodes(xs, q->x), alongNodes(ys, q->y)};
  return segs;
}

struct PhaseLegend {
  std::vector<RegimeClass> classes;
  std::vector<Tangential> markers;
  bool zero_line = false;
  bool borderline = false;
  std::vector<std::string> texts() const {
    std::vector<std::string> t = legendNames(classes);
    if (borderline) t.push_back(kBorderlineLegend);
    if (zero_line) t.push_back("\u03c9\u209c = 0");
    for (Tangential m : markers) t.push_back(tangentialLegend(m));
    return t;
  }
};

PhaseLegend phaseLegend(const std::vector<StatePointResult>& points,
                        const std::vector<analysis::Segment>& zero_line) {
  PhaseLegend l;
  l.classes = classesPresent(points);
  std::set<Tangential> markers;
  for (const StatePointResult& p : points)
    if (classified(p)) markers.insert(tangentialOf(p));
  for (Tangential t : {Tangential::With, Tangential::Against, Tangential::None})
    if (markers.count(t)) l.markers.push_back(t);
  l.zero_line = !zero_line.empty();
  l.borderline = std::any_of(points.begin(), points.end(), isBorderline);
  return l;
}

}  // namespace

SweepFigureLayout phaseDiagramLayout(const std::vector<StatePointResult>& points,
                                     const SweepFigureInfo& info) {
  checkWidth(info, "phase diagram");
  if (points.empty()) throw Error("sweep phase diagram: no state points");
  SweepFigureLayout out;
  out.grid = sweepGrid(points);
  const SweepGrid& g = out.grid;
  // Axes bounded by the grid: regions only where points ran.
  out.x_edges = gridEdges(g.alphas, 15);
  out.y_edges = gridEdges(g.frequencies, std::max(0.5, 0.1 * std::abs(g.frequencies.front())));
  const Font& font = figureFont();
  const FigureStyle& st = info.style;
  const double x_min = out.x_edges.front(), x_max = out.x_edges.back();
  const double y_min = out.y_edges.front(), y_max = out.y_edges.back();

  const PhaseLegend legend = phaseLegend(points, zeroTangentialLine(points, out));
  PlotLayoutOptions o;
  o.title = info.title, o.subtitle = info.subtitle, o.style = st;
  o.x_label = "phase shift \u03b1 [\u00b0]";
  o.y_label = "frequency f [Hz]";
  o.right_reserve = legendTextWidth(font, st, legend.texts());
  o.x_tick_step = alphaTickStep(info.width - 2 * o.right_reserve, x_max - x_min);
  const auto [dec_w, dec_h] =
      PlotAxes::decoration({0, 0, info.width, 1000}, x_min, x_max, y_min, y_max, o);
  const int plot_w = info.width - dec_w;
  // Cells about square, within reason.
  const double ratio = std::clamp(
      double(g.frequencies.size()) / std::max<std::size_t>(1, g.alphas.size()), 0.45, 1.0);
  out.width = info.width;
  out.height =
      info.height > 0 ? info.height : dec_h + static_cast<int>(std::lround(plot_w * ratio));
  out.panels = {PlotAxes::layout({0, 0, out.width, out.height}, x_min, x_max, y_min, y_max, o)};
  out.legend = out.panels[0].reserved;
  return out;
}

std::vector<PhaseCell> phaseDiagramCells(const std::vector<StatePointResult>& points,
                                         const SweepFigureInfo& info) {
  const SweepFigureLayout layout = phaseDiagramLayout(points, info);
  const PlotAxes& ax = layout.panels[0];
  const SweepGrid& g = layout.grid;
  std::vector<PhaseCell> cells;
  for (std::size_t fi = 0; fi < g.frequencies.size(); ++fi)
    for (std::size_t ai = 0; ai < g.alphas.size(); ++ai) {
      const int k = g.pointAt(static_cast<int>(fi), static_cast<int>(ai));
      if (k < 0) continue;
      cells.push_back({k, static_cast<int>(fi), static_cast<int>(ai),
                       cellPixels(ax, layout.x_edges[ai], layout.x_edges[ai + 1],
                                  layout.y_edges[fi], layout.y_edges[fi + 1])});
    }
  return cells;
}

Canvas phaseDiagram(const std::vector<StatePointResult>& points, const SweepFigureInfo& info) {
  const SweepFigureLayout layout = phaseDiagramLayout(points, info);
  const PlotAxes& ax = layout.panels[0];
  const SweepGrid& g = layout.grid;
  const FigureStyle& st = info.style;
  const Font& font = figureFont();
  Canvas canvas(layout.width, layout.height);
  clearFigure(canvas, st);

  const std::vector<analysis::Segment> zero_line = zeroTangentialLine(points, layout);
  {
    ClipTo clip(canvas, ax.plot);
    for (std::size_t fi = 0; fi < g.frequencies.size(); ++fi)
      for (std::size_t ai = 0; ai < g.alphas.size(); ++ai) {
        const int k = g.pointAt(static_cast<int>(fi), static_cast<int>(ai));
        if (k < 0) continue;
        const RegimeClass c = regimeClass(points[k]);
        const Rect r = cellPixels(ax, layout.x_edges[ai], layout.x_edges[ai + 1],
                                  layout.y_edges[fi], layout.y_edges[fi + 1]);
        fillRect(canvas, r, regimeFill(c));
        if (c == RegimeClass::Failed) {
          // An X over the middle of the cell, not reaching its neighbours.
          const double cx = r.x + 0.5 * (r.w - 1), cy = r.y + 0.5 * (r.h - 1);
          const double hx = 0.3 * r.w, hy = 0.3 * r.h;
          drawX(canvas, cx - hx, cy - hy, cx + hx, cy + hy, kFailedX, 1.6);
        } else if (c == RegimeClass::NotClassified) {
          drawNotClassifiedDots(canvas, r);
        } else if (isBorderline(points[k])) {
          drawHatch(canvas, r);
        }
      }
    for (const analysis::Segment& s : zero_line)
      drawLine(canvas, ax.pixelX(s.a.x), ax.pixelY(s.a.y), ax.pixelX(s.b.x), ax.pixelY(s.b.y),
               kZeroLinePx, kZeroLine);
  }
  drawPlotAxes(canvas, ax);
  // Markers whole, also on the grid's edge (the axes end at the outer
  // points); none where no direction was called.
  for (const StatePointResult& p : points)
    if (classified(p))
      drawTangentialMarker(canvas, ax.pixelX(p.alpha_deg), ax.pixelY(p.frequency), tangentialOf(p),
                           st.background);

  const PhaseLegend legend = phaseLegend(points, zero_line);
  LegendCursor lc{font, st, layout.legend.x, layout.legend.y};
  for (RegimeClass c : legend.classes) {
    const Rect sw = lc.swatch(28, 17);
    fillRect(canvas, sw, regimeFill(c));
    strokeRect(canvas, sw, 1, regimeInk(c));
    if (c == RegimeClass::Failed)
      drawX(canvas, sw.x + 5, sw.y + 3, sw.right() - 6, sw.bottom() - 4, kFailedX, 1.4);
    if (c == RegimeClass::NotClassified) drawNotClassifiedDots(canvas, sw);
    lc.text(canvas, regimeLegendName(c));
  }
  if (legend.borderline) {
    const Rect sw = lc.swatch(28, 17);
    fillRect(canvas, sw, st.background);
    drawHatch(canvas, sw);
    strokeRect(canvas, sw, 1, kFailedX);
    lc.text(canvas, kBorderlineLegend);
  }
  if (legend.zero_line) {
    lc.line(canvas, 15, kZeroLinePx, kZeroLine);
    lc.text(canvas, "\u03c9\u209c = 0");
  }
  for (Tangential t : legend.markers) {
    drawTangentialMarker(canvas, lc.symbolX(), lc.centreY(), t, st.background);
    lc.text(canvas, tangentialLegend(t));
  }
  return canvas;
}

// ---------------------------------------------------------------- atlas

namespace {

constexpr int kCellPad = 4;    // cell edge to the frame
constexpr int kCellFrame = 3;  // frame width

const Image* thumbnailOf(const std::vector<Image>& thumbnails, int k) {
  if (k < 0 || static_cast<std::size_t>(k) >= thumbnails.size()) return nullptr;
  const Image& t = thumbnails[k];
  return t.width > 0 && t.height > 0 ? &t : nullptr;
}

// The text size of the label tags.
int tagPx(const FigureStyle& st) {
  return std::max(10, st.tick_px - 3);
}

constexpr int kTagPad = 3;

// The atlas's tracer key: one text per band, band 0 (the centre) first.
std::vector<std::string> tracerLegendTexts(int bands) {
  std::vector<std::string> texts;
  for (int b = 0; b < bands; ++b) {
    std::string t = "tracers " + std::to_string(b + 1) + "/" + std::to_string(bands);
    if (b == 0) t += " (centre)";
    if (b + 1 == bands && bands > 1) t += " (rim)";
    texts.push_back(t);
  }
  return texts;
}

// The box of a label tag with its top-left corner at (x, y).
Rect tagBox(const Font& font, int x, int y, const std::string& text, int px) {
  const TextBounds b = font.bounds(text, px);
  return {x, y, std::max(0, b.right - b.left) + 2 * kTagPad,
          font.ascent(px) + font.descent(px) / 2 + kTagPad};
}

// White text on a `fill` box, top-left corner at (x, y).
void drawTag(Canvas& canvas, const Font& font, int x, int y, const std::string& text, int px,
             Rgba fill) {
  fillRect(canvas, tagBox(font, x, y, text, px), fill);
  font.draw(canvas, x + kTagPad - font.bounds(text, px).left, y + font.ascent(px) - 1 + kTagPad / 2,
            text, px, Rgba{255, 255, 255, 255});
}

}  // namespace

SweepFigureLayout atlasLayout(const std::vector<StatePointResult>& points,
                              const std::vector<Image>& thumbnails, const SweepFigureInfo& info) {
  if (info.atlas_cell_px <= 0) checkWidth(info, "thumbnail atlas");
  if (points.empty()) throw Error("sweep thumbnail atlas: no state points");
  SweepFigureLayout out;
  out.grid = sweepGrid(points);
  const SweepGrid& g = out.grid;
  const int nc = static_cast<int>(g.alphas.size()), nr = static_cast<int>(g.frequencies.size());
  const Font& font = figureFont();
  const FigureStyle& st = info.style;
  for (int i = 0; i <= nc; ++i) out.x_edges.push_back(i - 0.5);
  for (int j = 0; j <= nr; ++j) out.y_edges.push_back(j - 0.5);

  // Cell aspect from the first thumbnail there is.
  double aspect = 1;
  for (std::size_t k = 0; k < points.size(); ++k)
    if (const Image* t = thumbnailOf(thumbnails, static_cast<int>(k))) {
      aspect = std::clamp(double(t->height) / t->width, 0.4, 2.5);
      break;
    }

  PlotLayoutOptions o;
  o.title = info.title, o.subtitle = info.subtitle, o.style = st;
  o.x_label = "phase shift \u03b1 [\u00b0]";
  o.y_label = "frequency f [Hz]";
  for (int i = 0; i < nc; ++i) o.x_tick_values.push_back(i);
  for (int j = 0; j < nr; ++j) o.y_tick_values.push_back(j);
  {
    std::vector<std::string> texts = legendNames(classesPresent(points));
    for (const std::string& t : tracerLegendTexts(info.atlas_tracer_bands)) texts.push_back(t);
    o.right_reserve = legendTextWidth(font, st, texts);
  }
  // The cell size (atlas_cell_px = 0) depends on the decoration, which
  // depends on the labels, thinned by the cell size: measure with every
  // label first, then again with the thinned ones.
  o.x_tick_labels = thinnedLabels(font, g.alphas, 1e9, st.tick_px, false);
  o.y_tick_labels = thinnedLabels(font, g.frequencies, 1e9, st.tick_px, true);
  const double x0 = -0.5, x1 = nc - 0.5, y0 = -0.5, y1 = nr - 0.5;
  const Rect probe{0, 0, 4000, 4000};
  const auto [dec_w0, dec_h0] = PlotAxes::decoration(probe, x0, x1, y0, y1, o);
  int cell_w = info.atlas_cell_px;
  if (cell_w <= 0) cell_w = (info.width - dec_w0) / std::max(1, nc);
  int cell_h = static_cast<int>(std::lround(cell_w * aspect));
  if (info.height > 0) cell_h = (info.height - dec_h0) / std::max(1, nr);
  const int smallest = 2 * (kCellPad + kCellFrame) + 4;
  if (cell_w < smallest || cell_h < smallest)
    throw Error("sweep thumbnail atlas: cells of " + std::to_string(cell_w) + " x " +
                std::to_string(cell_h) + " px are too small");
  o.x_tick_labels = thinnedLabels(font, g.alphas, cell_w, st.tick_px, false);
  o.y_tick_labels = thinnedLabels(font, g.frequencies, cell_h, st.tick_px, true);
  const int dec_w = PlotAxes::decoration(probe, x0, x1, y0, y1, o).first;
  out.width = dec_w + nc * cell_w;
  // The title block wraps at the atlas's own width: measure its height there.
  const int dec_h = PlotAxes::decoration({0, 0, out.width, 4000}, x0, x1, y0, y1, o).second;
  out.height = dec_h + nr * cell_h;
  out.panels = {PlotAxes::layout({0, 0, out.width, out.height}, x0, x1, y0, y1, o)};
  out.legend = out.panels[0].reserved;
  return out;
}

Canvas thumbnailAtlas(const std::vector<StatePointResult>& points,
                      const std::vector<Image>& thumbnails, const SweepFigureInfo& info) {
  const SweepFigureLayout layout = atlasLayout(points, thumbnails, info);
  const PlotAxes& ax = layout.panels[0];
  const SweepGrid& g = layout.grid;
  const FigureStyle& st = info.style;
  const Font& font = figureFont();
  Canvas canvas(layout.width, layout.height);
  clearFigure(canvas, st);
  const int px = tagPx(st);

  for (std::size_t fi = 0; fi < g.frequencies.size(); ++fi)
    for (std::size_t ai = 0; ai < g.alphas.size(); ++ai) {
      const int k = g.pointAt(static_cast<int>(fi), static_cast<int>(ai));
      if (k < 0) continue;
      const RegimeClass c = regimeClass(points[k]);
      const Rect cell = cellPixels(ax, layout.x_edges[ai], layout.x_edges[ai + 1],
                                   layout.y_edges[fi], layout.y_edges[fi + 1]);
      const Rect room{cell.x + kCellPad + kCellFrame, cell.y + kCellPad + kCellFrame,
                      cell.w - 2 * (kCellPad + kCellFrame), cell.h - 2 * (kCellPad + kCellFrame)};
      Rect content = room;
      if (const Image* t = thumbnailOf(thumbnails, k)) {
        // Fitted and centred; the frame hugs the picture, not the cell.
        const double s = std::min(double(room.w) / t->width, double(room.h) / t->height);
        content.w = std::clamp(static_cast<int>(std::lround(t->width * s)), 1, room.w);
        content.h = std::clamp(static_cast<int>(std::lround(t->height * s)), 1, room.h);
        content.x = room.x + (room.w - content.w) / 2,
        content.y = room.y + (room.h - content.h) / 2;
        drawImage(canvas, *t, content);
      } else {
        fillRect(canvas, content, Rgba{244, 244, 244, 255});
        const std::string none = "no image";
        const int w = font.width(none, px);
        font.draw(canvas, content.x + (content.w - w) / 2,
                  content.y + content.h / 2 + font.ascent(px) / 2, none, px,
                  Rgba{140, 140, 140, 255});
      }
      strokeRect(canvas,
                 {content.x - kCellFrame, content.y - kCellFrame, content.w + 2 * kCellFrame,
                  content.h + 2 * kCellFrame},
                 kCellFrame, regimeInk(c));
      drawTag(canvas, font, content.x, content.y, regimeShortLabel(c), px, regimeInk(c));
    }
  drawPlotAxes(canvas, ax);

  LegendCursor lc{font, st, layout.legend.x, layout.legend.y};
  for (RegimeClass c : classesPresent(points)) {
    const std::string tag = regimeShortLabel(c);
    const Rect size = tagBox(font, 0, 0, tag, px);
    const Rect at = lc.swatch(size.w, size.h);
    drawTag(canvas, font, at.x, at.y, tag, px, regimeInk(c));
    lc.text(canvas, regimeLegendName(c));
  }
  const std::vector<std::string> tracers = tracerLegendTexts(info.atlas_tracer_bands);
  if (!tracers.empty()) ++lc.row;  // a blank row between the two keys
  for (std::size_t b = 0; b < tracers.size(); ++b) {
    const int side = std::max(8, font.ascent(st.tick_px));
    const Rect at = lc.swatch(side, side);
    fillRect(canvas, at, analysis::bandColour(static_cast<int>(b)));
    lc.text(canvas, tracers[b]);
  }
  return canvas;
}

}  // namespace panflow::figures
