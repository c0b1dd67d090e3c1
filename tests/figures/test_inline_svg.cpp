// Figures for the report page: inline SVG (ids prefixed, references kept
// within their figure), the phase diagram's clickable cells, markup
// escaping, and the measures-over-time figure of a run.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "panflow/analysis/state_point.hpp"
#include "panflow/core/error.hpp"
#include "panflow/figures/inline_svg.hpp"
#include "panflow/figures/run_figures.hpp"
#include "panflow/figures/sweep_figures.hpp"

namespace panflow::figures {
namespace {

using analysis::StatePointResult;

using analysis::Radial;
using analysis::Regime;

StatePointResult point(double f, double alpha, Regime regime, Radial radial, double omega_t) {
  StatePointResult p;
  p.frequency = f, p.alpha_deg = alpha;
  p.regime = regime, p.radial = radial;
  p.omega_t = omega_t, p.omega_t_se = 0.01;
  p.omega_r = radial == Radial::Inward ? -0.3 : radial == Radial::Outward ? 0.3 : 0.0;
  p.omega_r_se = 0.02;
  p.tangential = analysis::Tangential::With;
  p.confidence = 5;  // clear calls: no hatching
  return p;
}

// A 3 x 3 grid (f 10, 20, 30; alpha 0, 90, 180) of mixed regimes, omega_t > 0
// everywhere (no omega_t = 0 line over the cells), one node left out.
std::vector<StatePointResult> grid() {
  const Regime regimes[3][3] = {{Regime::Heap, Regime::Toroidal, Regime::Gas},
                                {Regime::Toroidal, Regime::Heap, Regime::Toroidal},
                                {Regime::Gas, Regime::Toroidal, Regime::Heap}};
  const Radial radials[3][3] = {{Radial::None, Radial::Inward, Radial::None},
                                {Radial::Outward, Radial::None, Radial::Inward},
                                {Radial::None, Radial::Outward, Radial::None}};
  std::vector<StatePointResult> pts;
  for (int fi = 0; fi < 3; ++fi)
    for (int ai = 0; ai < 3; ++ai) {
      if (fi == 2 && ai == 2) continue;  // a gap in the grid
      pts.push_back(point(10 + 10 * fi, 90 * ai, regimes[fi][ai], radials[fi][ai], 0.5 + fi));
    }
  return pts;
}

std::vector<std::string> matches(const std::string& text, const std::string& pattern) {
  std::vector<std::string> out;
  const std::regex re(pattern);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1]);
  return out;
}

std::string attributeOf(const std::string& tag, const std::string& name) {
  const auto m = matches(tag, "\\s" + name + "=\"([^\"]*)\"");
  return m.empty() ? "" : m[0];
}

TEST(InlineSvg, IdsArePrefixedAndEveryReferenceStaysInItsOwnFigure) {
  const auto pts = grid();
  SweepFigureInfo info;
  info.width = 800;
  const std::string a = phaseDiagramInlineSvg(pts, info, "pd-");
  const std::string b = inlineSvg(circulationFigure(pts, info), "cc-");
  std::set<std::string> ids_a, ids_b;
  for (const auto& id : matches(a, "\\sid=\"([^\"]*)\"")) ids_a.insert(id);
  for (const auto& id : matches(b, "\\sid=\"([^\"]*)\"")) ids_b.insert(id);
  ASSERT_GT(ids_a.size(), 10u);  // glyphs, clips and the cells
  ASSERT_GT(ids_b.size(), 10u);
  for (const auto& id : ids_a) EXPECT_EQ(id.rfind("pd-", 0), 0u) << id;
  for (const auto& id : ids_b) EXPECT_EQ(id.rfind("cc-", 0), 0u) << id;
  // Every reference resolves within its own figure (so never to the other's
  // glyph of the same Cairo name).
  int references = 0;
  for (const auto& [svg, ids] : {std::pair{a, ids_a}, std::pair{b, ids_b}}) {
    for (const std::string& pattern :
         {std::string("href=\"#([^\"]*)\""), std::string("url\\(#([^)]*)\\)")})
      for (const auto& ref : matches(svg, pattern)) {
        ++references;
        EXPECT_TRUE(ids.count(ref)) << "dangling reference #" << ref;
      }
    EXPECT_EQ(svg.find("<?xml"), std::string::npos);
    EXPECT_EQ(svg.rfind("<svg", 0), 0u);
    EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  }
  EXPECT_GT(references, 20);
}

TEST(InlineSvg, PhaseDiagramCellsLieOverTheirPointsRegions) {
  const auto pts = grid();
  SweepFigureInfo info;
  info.width = 900;
  const std::string svg = phaseDiagramInlineSvg(pts, info, "pd-");
  const auto cells = matches(svg, "(<rect class=\"cell\"[^>]*>)");
  ASSERT_EQ(cells.size(), pts.size()) << "one cell per point";

  const Image image = phaseDiagram(pts, info).image();
  const SweepFigureLayout layout = phaseDiagramLayout(pts, info);
  const PlotAxes& ax = layout.panels[0];
  std::set<int> seen;
  long area = 0;
  for (const std::string& cell : cells) {
    const int k = std::stoi(attributeOf(cell, "data-point"));
    ASSERT_GE(k, 0);
    ASSERT_LT(k, static_cast<int>(pts.size()));
    EXPECT_TRUE(seen.insert(k).second) << "point " << k << " has two cells";
    const StatePointResult& p = pts[static_cast<std::size_t>(k)];
    // The data attributes give the point's values exactly.
    EXPECT_EQ(std::stod(attributeOf(cell, "data-f")), p.frequency);
    EXPECT_EQ(std::stod(attributeOf(cell, "data-alpha")), p.alpha_deg);
    const int fi = std::stoi(attributeOf(cell, "data-fi")),
              ai = std::stoi(attributeOf(cell, "data-ai"));
    EXPECT_EQ(attributeOf(cell, "id"), "pd-cell-" + std::to_string(fi) + "-" + std::to_string(ai));
    EXPECT_EQ(layout.grid.frequencies[static_cast<std::size_t>(fi)], p.frequency);
    EXPECT_EQ(layout.grid.alphas[static_cast<std::size_t>(ai)], p.alpha_deg);
    // The rect covers pixels the figure filled with this point's regime
    // colour (sampled away from its marker).
    const int x = std::stoi(attributeOf(cell, "x")), y = std::stoi(attributeOf(cell, "y"));
    const int w = std::stoi(attributeOf(cell, "width")), h = std::stoi(attributeOf(cell, "height"));
    ASSERT_GT(w, 20);
    ASSERT_GT(h, 20);
    area += long(w) * h;
    const double mx = ax.pixelX(p.alpha_deg), my = ax.pixelY(p.frequency);
    const Rgba fill = regimeFill(regimeClass(p));
    int sampled = 0;
    for (double u : {0.1, 0.3, 0.5, 0.7, 0.9})
      for (double v : {0.1, 0.3, 0.5, 0.7, 0.9}) {
        const int sx = x + static_cast<int>(u * (w - 1)), sy = y + static_cast<int>(v * (h - 1));
        if (std::hypot(sx - mx, sy - my) < 12) continue;
        const Rgba c = image.at(sx, sy);
        EXPECT_LE(std::abs(c.r - fill.r) + std::abs(c.g - fill.g) + std::abs(c.b - fill.b), 6)
            << "point " << k << " at (" << sx << ", " << sy << ")";
        ++sampled;
      }
    EXPECT_GT(sampled, 15);
  }
  // The cells tile the plot except the missing node's quarter cell.
  EXPECT_LT(area, long(ax.plot.w) * ax.plot.h);
  EXPECT_GT(area, long(ax.plot.w) * ax.plot.h * 8 / 10);
}

TEST(InlineSvg, RejectsAPrefixThatIsNoIdAndADocumentWithoutSvg) {
  EXPECT_THROW(inlineSvg("<svg></svg>", "a b"), Error);
  EXPECT_THROW(inlineSvg("<svg></svg>", "x\"y"), Error);
  EXPECT_THROW(inlineSvg("<html></html>", "p-"), Error);
  EXPECT_EQ(inlineSvg("<?xml version=\"1.0\"?>\n<svg><g id=\"a\"/><use href=\"#a\"/></svg>", "p-",
                      "<rect/>", "class=\"c\""),
            "<svg class=\"c\"><g id=\"p-a\"/><use href=\"#p-a\"/><rect/></svg>\n");
}

RunMeasures series(std::size_t samples) {
  RunMeasures m;
  for (std::size_t i = 0; i < samples; ++i) {
    const double t = -0.1 + 1.1 * static_cast<double>(i) / static_cast<double>(samples - 1);
    m.drive_time.push_back(t);
    m.omega_t.push_back(2 + 0.5 * std::sin(400 * t));
    m.omega_r.push_back(-0.3 + 0.2 * std::cos(300 * t));
    m.com_height.push_back(0.02 + 0.001 * std::sin(50 * t));
  }
  for (int k = 1; k <= 25; ++k) {
    m.period_drive_time.push_back(k / 25.0);
    m.omega_t_period.push_back(2.0);
    m.omega_r_period.push_back(-0.3);
  }
  m.transient = 0.5;
  m.sigma = 0.001;
  return m;
}

TEST(RunMeasuresFigure, DrawsThePeriodAveragesWhereTheirValuesAre) {
  const RunMeasures m = series(1100);
  RunFigureInfo info;
  const std::vector<PlotAxes> axes = runMeasuresLayout(m, info);
  ASSERT_EQ(axes.size(), 3u);  // omega_t, omega_r, height
  const Image image = runMeasuresFigure(m, info).image();
  for (int panel = 0; panel < 2; ++panel) {
    const PlotAxes& ax = axes[static_cast<std::size_t>(panel)];
    const double value = panel == 0 ? 2.0 : -0.3;
    // Between two period marks the bold line runs at the value: dark blue.
    const int x = static_cast<int>(std::lround(ax.pixelX(0.62)));
    const int y = static_cast<int>(std::lround(ax.pixelY(value)));
    const Rgba c = image.at(x, y);
    EXPECT_GT(c.b - c.r, 60) << "panel " << panel << " at (" << x << ", " << y << ")";
    // The transient marker: grey dashes at t = 0.5 somewhere down the panel.
    const int tx = static_cast<int>(std::lround(ax.pixelX(0.5)));
    int grey = 0;
    for (int yy = ax.plot.y; yy < ax.plot.bottom(); ++yy) {
      const Rgba g = image.at(tx, yy);
      if (std::abs(g.r - g.g) < 8 && std::abs(g.g - g.b) < 8 && g.r < 170) ++grey;
    }
    EXPECT_GT(grey, ax.plot.h / 5) << "panel " << panel;
  }
  // Without heights: two panels.
  RunMeasures no_height = m;
  no_height.com_height.clear();
  EXPECT_EQ(runMeasuresLayout(no_height, info).size(), 2u);
}

TEST(RunMeasuresFigure, ALongRunGivesASmallSvg) {
  RunFigureInfo info;
  const std::size_t short_svg =
      runMeasuresFigure(series(2000), info).encode(FigureFormat::Svg).size();
  const std::size_t long_svg =
      runMeasuresFigure(series(200000), info).encode(FigureFormat::Svg).size();
  // Thinned to a few samples per pixel column: 100 x the samples, not 100 x the bytes.
  EXPECT_LT(long_svg, 3 * short_svg) << short_svg << " -> " << long_svg;
}

TEST(RunMeasuresFigure, MismatchedSeriesAreAnError) {
  RunMeasures m = series(100);
  m.omega_r.pop_back();
  EXPECT_THROW(runMeasuresFigure(m, {}), Error);
  RunMeasures p = series(100);
  p.omega_t_period.push_back(1);
  EXPECT_THROW(runMeasuresFigure(p, {}), Error);
  RunMeasures empty;
  EXPECT_THROW(runMeasuresFigure(empty, {}), Error);
}

}  // namespace
}  // namespace panflow::figures
