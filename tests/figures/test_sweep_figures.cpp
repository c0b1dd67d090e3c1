// Sweep figures (sweep_figures.hpp) and the independent-scale plot axes
// (plot.hpp) on synthetic state points.
// PANFLOW_RENDER_SAMPLES=<dir> also writes sample figures there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include "panflow/analysis/colour_maps.hpp"
#include "panflow/analysis/state_point.hpp"
#include "panflow/core/error.hpp"
#include "panflow/core/types.hpp"
#include "panflow/figures/plot.hpp"
#include "panflow/figures/sweep_figures.hpp"
#include "panflow/io/png.hpp"
#include "vector_check.hpp"

namespace panflow::figures {
namespace {

using analysis::StatePointResult;

const Rgba kWhite{255, 255, 255, 255};

void maybeWrite(const std::string& name, const Image& image) {
  if (const char* dir = std::getenv("PANFLOW_RENDER_SAMPLES"))
    io::writePng(std::string(dir) + "/" + name, image);
}

int colourDistance(Rgba a, Rgba b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}
bool isInk(Rgba c, int threshold = 40) {
  return colourDistance(c, kWhite) > threshold;
}
bool isDark(Rgba c) {
  return c.r < 70 && c.g < 70 && c.b < 70;
}

int px(double v) {
  return static_cast<int>(std::lround(v));
}

// Regime and directions by their file names ("toroidal", "inward", "with").
StatePointResult point(double f, double alpha, const std::string& regime = "heap",
                       const std::string& radial = "none", double omega_t = 0,
                       const std::string& tangential = "none") {
  StatePointResult p;
  p.frequency = f, p.alpha_deg = alpha;
  p.regime = analysis::parseName<analysis::Regime>(regime, "test point", "regime");
  p.radial = analysis::parseName<analysis::Radial>(radial, "test point", "radial");
  p.omega_t = omega_t;
  p.tangential = analysis::parseName<analysis::Tangential>(tangential, "test point", "tangential");
  p.confidence = 5;  // a clear call
  return p;
}

StatePointResult failed(double f, double alpha) {
  StatePointResult p;
  p.frequency = f, p.alpha_deg = alpha;
  p.status = analysis::RunStatus::Failed, p.failure = "energy drift";
  return p;
}

// ---------------------------------------------------------------- layout

// The longest titles and subtitles the sweep writes (sweep_outputs.cpp),
// with a long scene name: every text whole (wrapped, never cut) and inside.
TEST(SweepFigureLayout, LongestRealLabelsFitWithoutCutting) {
  const std::vector<StatePointResult> pts = {
      point(10, 0, "heap"), point(10, 144, "toroidal", "inward", 0.5, "with"), point(140, 0, "gas"),
      point(140, 144, "toroidal", "outward", -0.2, "against")};
  std::vector<Image> thumbs(pts.size(), Image(120, 90, Rgba{200, 30, 30, 255}));
  SweepFigureInfo info;
  info.subtitle =
      "large_15000_with_a_long_name: N = 15000, R = 33 \u03c3, A_c = 0.543 \u03c3, \u03b3 = "
      "1.5\u00b0, no lid, 12.5 s per point";
  const long before = textOverflows();
  info.title = "Circulation against the phase shift (period-averaged, \u00b1 1 SE)";
  const Canvas circulation = circulationFigure(pts, info);
  info.title = "Regimes over the forcing plane";
  const Canvas phase = phaseDiagram(pts, info);
  info.title = "Stroboscopic thumbnails (top view | section), bands by initial radius";
  const Canvas atlas = thumbnailAtlas(pts, thumbs, info);
  // One point: an atlas narrower than its title, which wraps onto more lines.
  const Canvas single = thumbnailAtlas({pts[0]}, {thumbs[0]}, info);
  EXPECT_LT(single.width(), 600);
  EXPECT_EQ(textOverflows(), before) << "a text reached outside its figure";
  EXPECT_GT(atlas.height(), 0);
  EXPECT_GT(circulation.height(), 0);
  EXPECT_GT(phase.height(), 0);
}

// ---------------------------------------------------------------- PlotAxes

TEST(PlotAxes, IndependentScalesMapDataToPixelsAndBack) {
  PlotLayoutOptions o;
  o.title = "title", o.x_label = "\u03b1 [\u00b0]", o.y_label = "\u03c9 [rad/s]";
  o.x_tick_step = 45;
  const PlotAxes a = PlotAxes::layout({0, 0, 900, 500}, 0, 360, -2, 3, o);
  EXPECT_NE(a.x_scale, a.y_scale);
  EXPECT_NEAR(a.x_scale, a.plot.w / 360.0, 1e-12);
  EXPECT_NEAR(a.y_scale, a.plot.h / 5.0, 1e-12);
  // The range ends lie on the outer edges of the plot's pixels.
  EXPECT_DOUBLE_EQ(a.pixelX(0), a.plot.x - 0.5);
  EXPECT_DOUBLE_EQ(a.pixelX(360), a.plot.right() - 0.5);
  EXPECT_DOUBLE_EQ(a.pixelY(3), a.plot.y - 0.5);
  EXPECT_DOUBLE_EQ(a.pixelY(-2), a.plot.bottom() - 0.5);
  // y up: larger values higher in the image.
  EXPECT_LT(a.pixelY(1), a.pixelY(0));
  for (double x : {0.0, 17.5, 200.0, 360.0}) EXPECT_NEAR(a.dataX(a.pixelX(x)), x, 1e-9);
  for (double y : {-2.0, -0.3, 0.0, 2.9}) EXPECT_NEAR(a.dataY(a.pixelY(y)), y, 1e-9);
  for (int c : {a.plot.x, a.plot.x + 77, a.plot.right() - 1})
    EXPECT_NEAR(a.pixelX(a.dataX(c)), c, 1e-9);

  const std::vector<double> xt = a.xTicks();
  ASSERT_EQ(xt.size(), 9u);
  EXPECT_DOUBLE_EQ(xt[2], 90);
  EXPECT_EQ(a.xTickLabels()[2], "90");

  // Tick marks below the frame at their columns, nothing between ticks.
  Canvas image(Image(900, 500, kWhite));
  drawPlotAxes(image, a);
  const int below = a.plot.bottom() + a.style.frame_px + 2;
  EXPECT_TRUE(isInk(image.pixel(px(a.pixelX(90)), below)));
  EXPECT_FALSE(isInk(image.pixel(px(a.pixelX(112.5)), below)));
  // Inside the plot stays empty.
  EXPECT_EQ(image.pixel(a.plot.x + a.plot.w / 2, a.plot.y + a.plot.h / 2), kWhite);
}

TEST(PlotAxes, ExplicitTicksAndReservedRoom) {
  PlotLayoutOptions o;
  o.x_tick_values = {0, 1, 2};
  o.x_tick_labels = {"a", "b", "c"};
  o.y_tick_values = {0, 1};  // labels printed exactly
  o.right_reserve = 150;
  const PlotAxes a = PlotAxes::layout({0, 0, 700, 400}, -0.5, 2.5, -0.5, 1.5, o);
  EXPECT_EQ(a.xTickLabels(), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(a.yTickLabels(), (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(a.reserved.w, 150);
  EXPECT_GT(a.reserved.x, a.plot.right());
  EXPECT_LE(a.reserved.right(), 700);
  const auto [dw, dh] = PlotAxes::decoration({0, 0, 700, 400}, -0.5, 2.5, -0.5, 1.5, o);
  EXPECT_EQ(a.plot.w, 700 - dw);
  EXPECT_EQ(a.plot.h, 400 - dh);

  o.x_tick_labels = {"a"};
  EXPECT_THROW(PlotAxes::layout({0, 0, 700, 400}, -0.5, 2.5, -0.5, 1.5, o), Error);
  EXPECT_THROW(PlotAxes::layout({0, 0, 700, 400}, 1, 1, 0, 1), Error);
}

TEST(PlotAxes, NiceRangeCoversAndRounds) {
  auto [lo, hi] = niceRange(-0.13, 0.72);
  EXPECT_LE(lo, -0.13);
  EXPECT_GE(hi, 0.72);
  EXPECT_LT(hi - lo, 1.5);
  std::tie(lo, hi) = niceRange(0, 0);
  EXPECT_LT(lo, 0);
  EXPECT_GT(hi, 0);
}

// ---------------------------------------------------------------- grid

TEST(SweepGrid, GroupsValuesWithinToleranceAndFindsNodes) {
  std::vector<StatePointResult> pts = {point(25.5, 0), point(25.5 * (1 + 1e-12), 90), point(10, 90),
                                       point(10, 0), failed(10, 0)};
  const SweepGrid g = sweepGrid(pts);
  EXPECT_EQ(g.frequencies, (std::vector<double>{10, 25.5}));
  EXPECT_EQ(g.alphas, (std::vector<double>{0, 90}));
  EXPECT_EQ(g.frequency_index[1], 1);
  EXPECT_EQ(g.pointAt(1, 1), 1);
  EXPECT_EQ(g.pointAt(0, 0), 3);  // the failed repeat does not replace the completed point
  // A point missing from the product grid.
  pts.erase(pts.begin() + 2);
  EXPECT_EQ(sweepGrid(pts).pointAt(0, 1), -1);
}

TEST(SweepGrid, GridEdgesStayWithinTheGrid) {
  EXPECT_EQ(gridEdges({0, 10, 40}, 15), (std::vector<double>{0, 5, 25, 40}));
  EXPECT_EQ(gridEdges({144}, 15), (std::vector<double>{129, 159}));
  EXPECT_TRUE(gridEdges({}, 1).empty());
}

// The sweep of the review: 10 and 140 Hz. The frequency axis runs from 10 to
// 140 Hz (no negative frequencies, no region below the lowest point), each
// point's region reaches half-way to the other.
TEST(PhaseDiagram, AxesEndAtTheGridAndBorderlineCallsAreHatched) {
  std::vector<StatePointResult> pts = {point(10, 144, "heap"), point(140, 144, "gas")};
  pts[1].confidence = 0.7;  // borderline
  SweepFigureInfo info;
  info.width = 900;
  const SweepFigureLayout l = phaseDiagramLayout(pts, info);
  const PlotAxes& a = l.panels[0];
  EXPECT_DOUBLE_EQ(a.y_min, 10);
  EXPECT_DOUBLE_EQ(a.y_max, 140);
  EXPECT_EQ(l.y_edges, (std::vector<double>{10, 75, 140}));
  for (double t : a.yTicks()) EXPECT_GE(t, 10) << "tick below the lowest point";
  const Image image = phaseDiagram(pts, info).image();
  // The confident heap cell is plain; the borderline gas cell carries
  // hatching: along a row, some pixels are darker than the fill.
  auto darker = [&](double f) {
    int n = 0;
    const int row = px(a.pixelY(f));
    for (int x = a.plot.x + 20; x < a.plot.right() - 20; ++x) {
      const Rgba c = image.at(x, row);
      const bool near_marker = std::abs(x - a.pixelX(144)) < 12;
      if (!near_marker && c.r + c.g + c.b < 3 * 150) ++n;
    }
    return n;
  };
  EXPECT_EQ(darker(40), 0);
  EXPECT_GT(darker(110), 10);
  EXPECT_TRUE(isBorderline(pts[1]));
  EXPECT_FALSE(isBorderline(pts[0]));
  EXPECT_FALSE(isBorderline(failed(10, 0)));
}

// A completed point too short to classify is not a failure: its own class,
// fill, dots instead of the failure's X, no direction marker, and a legend
// entry of its own.
TEST(PhaseDiagram, NotClassifiedPointsLookUnlikeFailedOnes) {
  StatePointResult too_short = point(40, 0);
  too_short.regime.reset(), too_short.tangential.reset(), too_short.radial.reset();
  too_short.confidence = 0, too_short.omega_t = 0.4;
  EXPECT_EQ(regimeClass(too_short), RegimeClass::NotClassified);
  EXPECT_EQ(regimeClass(failed(40, 0)), RegimeClass::Failed);
  EXPECT_FALSE(isBorderline(too_short));
  EXPECT_NE(regimeFill(RegimeClass::NotClassified), regimeFill(RegimeClass::Failed));
  EXPECT_NE(regimeInk(RegimeClass::NotClassified), regimeInk(RegimeClass::Failed));
  EXPECT_STRNE(regimeShortLabel(RegimeClass::NotClassified), regimeShortLabel(RegimeClass::Failed));
  EXPECT_STRNE(regimeLegendName(RegimeClass::NotClassified), regimeLegendName(RegimeClass::Failed));

  // Every omega_t positive: no omega_t = 0 line crosses the cells.
  const std::vector<StatePointResult> pts = {point(10, 0, "heap", "none", 0.5, "with"),
                                             failed(10, 144), too_short,
                                             point(40, 144, "heap", "none", 0.5, "with")};
  SweepFigureInfo info;
  info.width = 900;
  const SweepFigureLayout l = phaseDiagramLayout(pts, info);
  const Image image = phaseDiagram(pts, info).image();
  maybeWrite("sweep_phase_not_classified.png", image);
  const PlotAxes& a = l.panels[0];
  // Dark neutral pixels (the failure's X, a marker) and slate ones (the dots).
  auto neutralDark = [](Rgba c) { return c.r < 200 && std::abs(c.b - c.r) < 6; };
  auto slate = [](Rgba c) { return c.b - c.r > 14; };
  auto count = [&](const Rect& r, auto&& pred) {
    int n = 0;
    for (int y = r.y + 3; y < r.bottom() - 3; ++y)
      for (int x = r.x + 3; x < r.right() - 3; ++x) n += pred(image.at(x, y)) ? 1 : 0;
    return n;
  };
  auto cell = [&](int point) {
    for (const PhaseCell& c : phaseDiagramCells(pts, info))
      if (c.point == point) return c.pixels;
    return Rect{};
  };
  const Rect failed_cell = cell(1), short_cell = cell(2);
  ASSERT_GT(short_cell.w, 20);
  EXPECT_GT(count(failed_cell, neutralDark), 50);  // the X
  EXPECT_EQ(count(failed_cell, slate), 0);
  EXPECT_EQ(count(short_cell, neutralDark), 0);  // no X, no marker
  EXPECT_GT(count(short_cell, slate), 50);       // the dots
  int fill = 0;
  for (int y = short_cell.y + 3; y < short_cell.bottom() - 3; ++y)
    for (int x = short_cell.x + 3; x < short_cell.right() - 3; ++x)
      fill += image.at(x, y) == regimeFill(RegimeClass::NotClassified) ? 1 : 0;
  EXPECT_GT(fill, short_cell.w * short_cell.h / 2);

  // The legend right of the plot has the dotted swatch only when such a point is there.
  const Rect legend{a.plot.right() + 1, 0, image.width - a.plot.right() - 1, image.height};
  EXPECT_GT(count(legend, slate), 5);
  std::vector<StatePointResult> classified = pts;
  classified[2] = point(40, 0, "heap", "none", 0.5, "with");
  const Image plain = phaseDiagram(classified, info).image();
  int plain_slate = 0;
  for (int y = 0; y < plain.height; ++y)
    for (int x = a.plot.right() + 1; x < plain.width; ++x) plain_slate += slate(plain.at(x, y));
  EXPECT_EQ(plain_slate, 0);
}

TEST(SweepGrid, CellEdgesHalfWayWithNonUniformSpacing) {
  EXPECT_EQ(cellEdges({0, 10, 40}, 0, 360), (std::vector<double>{-5, 5, 25, 55}));
  EXPECT_EQ(cellEdges({144}, 0, 360), (std::vector<double>{0, 360}));
  EXPECT_EQ(cellEdges({60}, 5, 55), (std::vector<double>{5, 60}));
  EXPECT_TRUE(cellEdges({}, 0, 1).empty());
}

// ---------------------------------------------------------------- phase diagram

// A pixel of the cell away from its point's marker: the middle column, a
// fifth of the way up from the bottom edge (points lie at 1/3 or 1/2 of their
// cells here).
Rgba cellSample(const Image& image, const SweepFigureLayout& l, int fi, int ai) {
  const PlotAxes& a = l.panels[0];
  const double x = a.pixelX(0.5 * (l.x_edges[ai] + l.x_edges[ai + 1]));
  const double y = a.pixelY(0.8 * l.y_edges[fi] + 0.2 * l.y_edges[fi + 1]);
  return image.at(px(x), px(y));
}

TEST(PhaseDiagram, CellsTakeTheirClassColourOnANonUniformGrid) {
  // f 10, 20, 40 Hz x alpha 0, 60, 150, 180 degrees; (40, 180) missing.
  const std::vector<double> fs = {10, 20, 40}, as = {0, 60, 150, 180};
  std::vector<StatePointResult> pts;
  for (double f : fs)
    for (double a : as) {
      if (f == 40 && a == 180) continue;
      if (f == 10)
        pts.push_back(point(f, a, "heap"));
      else if (f == 20)
        pts.push_back(point(f, a, "toroidal", a < 100 ? "outward" : "inward"));
      else
        pts.push_back(point(f, a, "gas"));
    }
  pts[1] = failed(10, 60);
  pts[7] = point(20, 180, "toroidal", "none");
  SweepFigureInfo info;
  info.width = 1000;
  const SweepFigureLayout l = phaseDiagramLayout(pts, info);
  const Image image = phaseDiagram(pts, info).image();
  testing::expectVectorFormatsMatchPng(phaseDiagram(pts, info), "phase_diagram");
  ASSERT_EQ(image.width, l.width);
  ASSERT_EQ(image.height, l.height);
  maybeWrite("sweep_phase_classes.png", image);

  // Cells centred on the points, the axes ending at the outer points.
  EXPECT_EQ(l.x_edges, (std::vector<double>{0, 30, 105, 165, 180}));
  EXPECT_EQ(l.y_edges, (std::vector<double>{10, 15, 30, 40}));
  EXPECT_DOUBLE_EQ(l.panels[0].x_min, 0);
  EXPECT_DOUBLE_EQ(l.panels[0].x_max, 180);
  EXPECT_DOUBLE_EQ(l.panels[0].y_min, 10);
  EXPECT_DOUBLE_EQ(l.panels[0].y_max, 40);
  EXPECT_EQ(cellSample(image, l, 0, 0), regimeFill(RegimeClass::Heap));
  EXPECT_EQ(cellSample(image, l, 0, 2), regimeFill(RegimeClass::Heap));
  EXPECT_EQ(cellSample(image, l, 0, 1), regimeFill(RegimeClass::Failed));
  EXPECT_EQ(cellSample(image, l, 1, 0), regimeFill(RegimeClass::ToroidalOutward));
  EXPECT_EQ(cellSample(image, l, 1, 1), regimeFill(RegimeClass::ToroidalOutward));
  EXPECT_EQ(cellSample(image, l, 1, 2), regimeFill(RegimeClass::ToroidalInward));
  EXPECT_EQ(cellSample(image, l, 1, 3), regimeFill(RegimeClass::ToroidalUnclear));
  EXPECT_EQ(cellSample(image, l, 2, 1), regimeFill(RegimeClass::Gas));
  EXPECT_EQ(cellSample(image, l, 2, 3), kWhite);  // no point there

  // The cell boundary between alpha 60 and 150 lies at 105 (half-way), not
  // at the plot's middle: two pixels either side differ.
  const PlotAxes& a = l.panels[0];
  const int row = px(a.pixelY(25));
  EXPECT_EQ(image.at(px(a.pixelX(105)) - 2, row), regimeFill(RegimeClass::ToroidalOutward));
  EXPECT_EQ(image.at(px(a.pixelX(105)) + 2, row), regimeFill(RegimeClass::ToroidalInward));
}

TEST(PhaseDiagram, MarkersShowTheTangentialDirection) {
  std::vector<StatePointResult> pts = {point(10, 0, "heap", "none", 0.5, "with"),
                                       point(10, 120, "heap", "none", -0.5, "against"),
                                       point(10, 240, "heap", "none", 0.01, "none"),
                                       failed(20, 0),
                                       point(20, 120),
                                       point(20, 240)};
  SweepFigureInfo info;
  info.width = 1000;
  const SweepFigureLayout l = phaseDiagramLayout(pts, info);
  const Image image = phaseDiagram(pts, info).image();
  const PlotAxes& a = l.panels[0];
  auto at = [&](double alpha, double f, double dx = 0) {
    return image.at(px(a.pixelX(alpha) + dx), px(a.pixelY(f)));
  };
  EXPECT_TRUE(isDark(at(0, 10)));        // filled
  EXPECT_FALSE(isDark(at(120, 10)));     // open: light centre...
  EXPECT_TRUE(isDark(at(120, 10, 5)));   // ...dark ring
  EXPECT_TRUE(isDark(at(240, 10)));      // small dot
  EXPECT_FALSE(isDark(at(240, 10, 5)));  // only small
  EXPECT_FALSE(isDark(at(0, 20)));       // failed: no marker
}

TEST(PhaseDiagram, ZeroTangentialLineRunsBetweenOppositeSigns) {
  // omega_t > 0 at alpha 0 and 90, < 0 at 180 and 270, for f = 10, 20, 30.
  std::vector<StatePointResult> pts;
  for (double f : {10.0, 20.0, 30.0})
    for (double a : {0.0, 90.0, 180.0, 270.0}) {
      const double w = a < 135 ? 1.0 : -1.0;
      pts.push_back(point(f, a, "toroidal", "outward", w, w > 0 ? "with" : "against"));
    }
  SweepFigureInfo info;
  info.width = 1100;
  const SweepFigureLayout l = phaseDiagramLayout(pts, info);
  const Image image = phaseDiagram(pts, info).image();
  maybeWrite("sweep_phase_zero_line.png", image);
  const PlotAxes& a = l.panels[0];
  // On the boundary between alpha 90 and 180 (between the marker rows).
  for (double f : {12.5, 15.0, 25.0, 27.5}) {
    const int row = px(a.pixelY(f)), col = px(a.pixelX(135));
    EXPECT_TRUE(isDark(image.at(col, row))) << "f = " << f;
    // A thick line: a pixel either side too, but not 6 px away.
    EXPECT_TRUE(isDark(image.at(col - 1, row)) && isDark(image.at(col + 1, row)));
    EXPECT_FALSE(isDark(image.at(col - 6, row)));
    EXPECT_FALSE(isDark(image.at(col + 6, row)));
  }
  // Nothing dark where all omega_t are positive (alpha 0 to 90), away from
  // the markers.
  int dark = 0;
  // (Inside the frame: the axes now end at the outer points.)
  for (int y = std::max(a.plot.y, px(a.pixelY(30)));
       y <= std::min(a.plot.bottom() - 1, px(a.pixelY(10))); ++y)
    for (int x = std::max(a.plot.x, px(a.pixelX(0))); x <= px(a.pixelX(90)); ++x) {
      bool near_marker = false;
      for (double f : {10.0, 20.0, 30.0})
        for (double al : {0.0, 90.0})
          near_marker = near_marker || std::hypot(x - a.pixelX(al), y - a.pixelY(f)) < 9;
      if (!near_marker && isDark(image.at(x, y))) ++dark;
    }
  EXPECT_EQ(dark, 0);
}

TEST(PhaseDiagram, ZeroLineInterpolatesOnUnequalValues) {
  // +1 at alpha 90, -3 at 180: the zero lies a quarter of the way, at 112.5.
  std::vector<StatePointResult> pts;
  for (double f : {10.0, 20.0}) {
    pts.push_back(point(f, 90, "heap", "none", 1.0, "with"));
    pts.push_back(point(f, 180, "heap", "none", -3.0, "against"));
  }
  SweepFigureInfo info;
  info.width = 1000;
  const SweepFigureLayout l = phaseDiagramLayout(pts, info);
  const Image image = phaseDiagram(pts, info).image();
  const PlotAxes& a = l.panels[0];
  const int row = px(a.pixelY(15));
  EXPECT_TRUE(isDark(image.at(px(a.pixelX(112.5)), row)));
  EXPECT_FALSE(isDark(image.at(px(a.pixelX(135)), row)));
}

TEST(PhaseDiagram, FailedPointsBreakTheZeroLine) {
  // The only sign change is next to a failed point: no line can be drawn.
  std::vector<StatePointResult> pts = {point(10, 0, "heap", "none", 1), failed(10, 90),
                                       point(20, 0, "heap", "none", 1),
                                       point(20, 90, "heap", "none", 1)};
  pts[1].omega_t = -1;  // a failed point's numbers are not used
  SweepFigureInfo info;
  info.width = 900;
  const SweepFigureLayout l = phaseDiagramLayout(pts, info);
  const Image image = phaseDiagram(pts, info).image();
  const PlotAxes& a = l.panels[0];
  int dark = 0;
  const int row = px(a.pixelY(15));
  for (int x = a.plot.x; x < a.plot.right(); ++x) dark += isDark(image.at(x, row));
  EXPECT_EQ(dark, 0);
}

// ---------------------------------------------------------------- circulation

TEST(CirculationFigure, MarkersErrorBarsAndSkippedFailures) {
  std::vector<StatePointResult> pts;
  for (double a : {0.0, 90.0, 180.0, 270.0, 360.0}) {
    StatePointResult p = point(20, a, "toroidal", "outward", 0.1, "with");
    p.omega_t_se = 0.02, p.omega_r = 0.05, p.omega_r_se = 0.01;
    pts.push_back(p);
    StatePointResult q = point(10, a, "heap", "none", -0.5, "against");
    q.omega_t_se = 0.01, q.omega_r = -0.02, q.omega_r_se = 0.005;
    pts.push_back(q);
  }
  // The point under test: f = 20 Hz, alpha = 180, omega_t = 0.5 +- 0.2.
  pts[4].omega_t = 0.5, pts[4].omega_t_se = 0.2;
  pts[4].omega_r = -0.1, pts[4].omega_r_se = 0;
  // A failed point (whose numbers must not be drawn) at alpha 45, f = 10.
  StatePointResult bad = failed(10, 45);
  bad.omega_t = 0.3, bad.omega_r = 0.04;
  pts.push_back(bad);
  StatePointResult off_scale = failed(10, 225);
  off_scale.omega_t = 50;  // would stretch the range if it counted
  pts.push_back(off_scale);

  SweepFigureInfo info;
  info.width = 1200;
  info.title = "circulation";
  const SweepFigureLayout l = circulationLayout(pts, info);
  const Image image = circulationFigure(pts, info).image();
  testing::expectVectorFormatsMatchPng(circulationFigure(pts, info), "circulation");
  maybeWrite("sweep_circulation_test.png", image);
  ASSERT_EQ(l.panels.size(), 2u);
  const PlotAxes& t = l.panels[0];
  const PlotAxes& r = l.panels[1];
  EXPECT_EQ(t.plot.x, r.plot.x);  // panels line up
  EXPECT_EQ(t.plot.w, r.plot.w);
  EXPECT_LT(t.plot.bottom(), r.plot.y);
  EXPECT_DOUBLE_EQ(t.x_min, 0);
  EXPECT_DOUBLE_EQ(t.x_max, 360);
  // y range: all mean +- se of completed points, and 0.
  EXPECT_GE(t.y_max, 0.7);
  EXPECT_LT(t.y_max, 1.5);
  EXPECT_LE(t.y_min, -0.51);
  EXPECT_LE(r.y_min, -0.1);
  EXPECT_GE(r.y_max, 0.06);

  const Rgba c20 = seriesColour(20, 1, 2, 10, 20, info);
  const Rgba c10 = seriesColour(10, 0, 2, 10, 20, info);
  ASSERT_GT(colourDistance(c10, c20), 60);
  // Marker centres.
  const int x = px(t.pixelX(180));
  EXPECT_EQ(image.at(x, px(t.pixelY(0.5))), c20);
  EXPECT_EQ(image.at(px(t.pixelX(90)), px(t.pixelY(-0.5))), c10);
  EXPECT_EQ(image.at(px(r.pixelX(180)), px(r.pixelY(-0.1))), c20);
  // The error bar reaches 0.5 +- 0.2, with caps, and ends there.
  const double hi = t.pixelY(0.7), lo = t.pixelY(0.3);
  ASSERT_GT(lo - hi, 40);
  EXPECT_EQ(colourDistance(image.at(x, px(0.5 * (hi + lo) - 0.25 * (lo - hi))), c20), 0);
  EXPECT_LT(colourDistance(image.at(x, px(hi) + 1), c20), 30);
  EXPECT_LT(colourDistance(image.at(x, px(lo) - 1), c20), 30);
  EXPECT_LT(colourDistance(image.at(x + 3, px(hi)), c20), 60);  // cap
  EXPECT_LT(colourDistance(image.at(x - 3, px(lo)), c20), 60);
  EXPECT_EQ(image.at(x, px(hi) - 4), kWhite);
  EXPECT_EQ(image.at(x + 3, px(hi) - 4), kWhite);
  // Failed points: nothing at their values.
  for (int dy = -3; dy <= 3; ++dy)
    for (int dx = -3; dx <= 3; ++dx) {
      EXPECT_EQ(image.at(px(t.pixelX(45)) + dx, px(t.pixelY(0.3)) + dy), kWhite);
      EXPECT_EQ(image.at(px(r.pixelX(45)) + dx, px(r.pixelY(0.04)) + dy), kWhite);
    }
}

// Lines join neighbours one grid step (36 degrees) apart only: f = 10 Hz
// misses 72 to 144, so nothing joins 36 and 180 (a failed point at 252 leaves
// a gap too); the grid 0..324 closes the circle, so the line runs from 324 on
// to 360 (the point at 0 again). A grid ending at 288 does not close: no line
// past its last point.
TEST(CirculationFigure, LinesBreakAtMissingPointsAndWrapOnlyAClosedGrid) {
  auto curve = [](double a) { return 0.6 * std::cos(degToRad(a)); };
  auto sweepPoints = [&](double last_alpha) {
    std::vector<StatePointResult> pts;
    for (double a = 0; a <= last_alpha + 1e-9; a += 36) {
      pts.push_back(point(20, a, "heap", "none", -0.9));  // far below, in another colour
      if (a >= 72 && a <= 144) continue;
      if (a == 252) {
        pts.push_back(failed(10, a));
        continue;
      }
      pts.push_back(point(10, a, "toroidal", "outward", curve(a)));
    }
    return pts;
  };
  SweepFigureInfo info;
  info.width = 1200;
  const Rgba c10 = seriesColour(10, 0, 2, 10, 20, info);
  auto lineAt = [&](const Image& image, const PlotAxes& t, double a0, double a1) {
    // The middle of the straight line from (a0, curve(a0)) to (a1, curve(a1)).
    const double x = 0.5 * (t.pixelX(a0) + t.pixelX(a1));
    const double y = 0.5 * (t.pixelY(curve(a0)) + t.pixelY(curve(a1)));
    return colourDistance(image.at(px(x), px(y)), c10) < 60;
  };

  const std::vector<StatePointResult> closed = sweepPoints(324);
  const SweepFigureLayout l = circulationLayout(closed, info);
  const Image image = circulationFigure(closed, info).image();
  maybeWrite("sweep_circulation_gaps.png", image);
  const PlotAxes& t = l.panels[0];
  EXPECT_TRUE(lineAt(image, t, 0, 36));
  EXPECT_TRUE(lineAt(image, t, 180, 216));
  EXPECT_FALSE(lineAt(image, t, 36, 180));   // across the missing points
  EXPECT_FALSE(lineAt(image, t, 216, 288));  // across the failed one
  EXPECT_TRUE(lineAt(image, t, 288, 324));
  // The wrap: from 324 to 360, where the point at 0 repeats.
  const double x = 0.5 * (t.pixelX(324) + t.pixelX(360));
  const double y = 0.5 * (t.pixelY(curve(324)) + t.pixelY(curve(0)));
  EXPECT_LT(colourDistance(image.at(px(x), px(y)), c10), 60);

  const std::vector<StatePointResult> open = sweepPoints(288);
  const SweepFigureLayout lo = circulationLayout(open, info);
  const Image open_image = circulationFigure(open, info).image();
  const PlotAxes& to = lo.panels[0];
  EXPECT_TRUE(lineAt(open_image, to, 180, 216));
  const double xo = 0.5 * (to.pixelX(288) + to.pixelX(360));
  const double yo = 0.5 * (to.pixelY(curve(288)) + to.pixelY(curve(0)));
  EXPECT_GT(colourDistance(open_image.at(px(xo), px(yo)), c10), 60);
}

TEST(CirculationFigure, ManyFrequenciesGetAColourBarAndNoCompletedPointThrows) {
  std::vector<StatePointResult> pts;
  for (int k = 0; k < 14; ++k)
    for (double a : {0.0, 180.0}) {
      StatePointResult p = point(5 + 3.5 * k, a, "heap", "none", 0.02 * k * (a > 0 ? 1 : -1));
      p.omega_t_se = 0.01;
      pts.push_back(p);
    }
  SweepFigureInfo info;
  info.width = 1200;
  const SweepFigureLayout l = circulationLayout(pts, info);
  const Image image = circulationFigure(pts, info).image();
  maybeWrite("sweep_circulation_bar.png", image);
  // The colour bar's gradient spans both panels: viridis at its ends.
  const int x = l.legend.x + l.legend.w / 2;
  EXPECT_GT(l.legend.h, l.panels[0].plot.h);
  EXPECT_LT(colourDistance(image.at(x, l.legend.bottom() - 1), analysis::colourMap("viridis", 0)),
            8);
  EXPECT_LT(colourDistance(image.at(x, l.legend.y), analysis::colourMap("viridis", 1)), 8);

  EXPECT_THROW(circulationFigure({failed(10, 0)}, info), Error);
}

// ---------------------------------------------------------------- atlas

TEST(ThumbnailAtlas, CellsShowTheirThumbnailsHighestFrequencyOnTop) {
  std::vector<StatePointResult> pts = {point(10, 0), point(10, 90, "toroidal", "outward"),
                                       point(30, 0, "gas"), failed(30, 90),
                                       point(20, 90, "toroidal", "inward")};
  const std::vector<Rgba> colours = {
      {200, 30, 30, 255}, {30, 160, 40, 255}, {40, 60, 200, 255}, {230, 200, 20, 255}, {}};
  std::vector<Image> thumbs;
  for (std::size_t i = 0; i + 1 < colours.size(); ++i) thumbs.emplace_back(120, 90, colours[i]);
  thumbs.emplace_back();  // the last point has no thumbnail
  SweepFigureInfo info;
  info.title = "atlas";
  info.atlas_cell_px = 150;
  const SweepFigureLayout l = atlasLayout(pts, thumbs, info);
  const Image image = thumbnailAtlas(pts, thumbs, info).image();
  testing::expectVectorFormatsMatchPng(thumbnailAtlas(pts, thumbs, info), "atlas");
  maybeWrite("sweep_atlas_test.png", image);
  const PlotAxes& a = l.panels[0];
  EXPECT_NEAR(a.x_scale, 150, 1e-9);
  EXPECT_NEAR(a.y_scale, 113, 1e-9);  // the thumbnails' aspect ratio, whole pixels
  EXPECT_EQ(a.xTickLabels(), (std::vector<std::string>{"0", "90"}));
  EXPECT_EQ(a.yTickLabels(), (std::vector<std::string>{"10", "20", "30"}));

  // Column = alpha index, row = frequency index (y up: highest f at the top).
  auto centre = [&](int fi, int ai) { return image.at(px(a.pixelX(ai)), px(a.pixelY(fi))); };
  EXPECT_EQ(centre(0, 0), colours[0]);
  EXPECT_EQ(centre(0, 1), colours[1]);
  EXPECT_EQ(centre(2, 0), colours[2]);
  EXPECT_EQ(centre(2, 1), colours[3]);
  EXPECT_LT(a.pixelY(2), a.pixelY(0));
  EXPECT_EQ(centre(1, 0), kWhite);      // no point at (20 Hz, 0)
  EXPECT_NE(centre(1, 1), colours[3]);  // no thumbnail: not a neighbour's
  // Light "no image" fill (above the words at the centre).
  EXPECT_FALSE(isInk(image.at(px(a.pixelX(1)), px(a.pixelY(1)) - 25), 30));

  // Scanning into a cell from its left edge, the first ink is the frame in
  // the regime's colour.
  auto frame = [&](int fi, int ai) {
    const int row = px(a.pixelY(fi));
    for (int x = px(a.pixelX(ai - 0.5)) + 1; x < px(a.pixelX(ai)); ++x)
      if (image.at(x, row) != kWhite) return image.at(x, row);
    return kWhite;
  };
  EXPECT_EQ(frame(0, 0), regimeInk(RegimeClass::Heap));
  EXPECT_EQ(frame(0, 1), regimeInk(RegimeClass::ToroidalOutward));
  EXPECT_EQ(frame(2, 1), regimeInk(RegimeClass::Failed));
  EXPECT_EQ(frame(1, 1), regimeInk(RegimeClass::ToroidalInward));
}

TEST(ThumbnailAtlas, DrawImageScalesAndKeepsUniformColours) {
  // A 2 x 2 checker of 2 px squares drawn 10x larger: each quarter keeps its
  // colour away from the edges between them; a uniform image stays uniform.
  Image checker(4, 4, kWhite);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      if ((x / 2 + y / 2) % 2 == 0) checker.set(x, y, Rgba{0, 0, 0, 255});
  Canvas big(Image(60, 60, Rgba{0, 255, 0, 255}));
  drawImage(big, checker, {10, 10, 40, 40});
  EXPECT_EQ(big.pixel(15, 15), (Rgba{0, 0, 0, 255}));
  EXPECT_EQ(big.pixel(44, 15), kWhite);
  EXPECT_EQ(big.pixel(44, 44), (Rgba{0, 0, 0, 255}));
  EXPECT_EQ(big.pixel(5, 30), (Rgba{0, 255, 0, 255}));  // outside dest: untouched
  EXPECT_EQ(big.pixel(55, 30), (Rgba{0, 255, 0, 255}));
  Canvas up(Image(30, 20, kWhite));
  drawImage(up, Image(3, 2, Rgba{10, 20, 30, 255}), {0, 0, 30, 20});
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 30; ++x) ASSERT_EQ(up.pixel(x, y), (Rgba{10, 20, 30, 255}));
}

// ---------------------------------------------------------------- samples

// A plausible sweep: heap at low f, toroidal in between (radial sign
// switching with alpha), gas at the top; a failed point or two.
std::vector<StatePointResult> sampleSweep(const std::vector<double>& fs,
                                          const std::vector<double>& as) {
  std::vector<StatePointResult> pts;
  for (double f : fs)
    for (double a : as) {
      StatePointResult p;
      p.frequency = f, p.alpha_deg = a;
      const double rad = degToRad(a);
      const double amp = 0.15 + 0.02 * f;
      p.omega_t = amp * std::cos(rad - degToRad(40)) + 0.1;
      p.omega_t_se = 0.03 + 0.002 * f;
      p.omega_r = (f > 15 ? 0.2 : 0.01) * std::sin(rad - degToRad(20));
      p.omega_r_se = 0.02;
      p.tangential = std::abs(p.omega_t) < 3 * p.omega_t_se ? analysis::Tangential::None
                     : p.omega_t > 0                        ? analysis::Tangential::With
                                                            : analysis::Tangential::Against;
      if (f > 46) {
        p.regime = analysis::Regime::Gas, p.radial = analysis::Radial::None;
      } else if (std::abs(p.omega_r) > std::max(3 * p.omega_r_se, 0.05)) {
        p.regime = analysis::Regime::Toroidal,
        p.radial = p.omega_r > 0 ? analysis::Radial::Outward : analysis::Radial::Inward;
      } else if (f > 15 && std::abs(p.omega_r) > 0.04) {
        p.regime = analysis::Regime::Toroidal, p.radial = analysis::Radial::None;
      } else {
        p.regime = analysis::Regime::Heap, p.radial = analysis::Radial::None;
      }
      pts.push_back(p);
    }
  return pts;
}

TEST(SweepFigureSamples, WriteSamples) {
  const char* dir = std::getenv("PANFLOW_RENDER_SAMPLES");
  if (!dir) GTEST_SKIP() << "set PANFLOW_RENDER_SAMPLES=<dir> to write sample figures";
  std::vector<double> as, fs;
  for (int k = 0; k < 24; ++k) as.push_back(15.0 * k);
  for (double f = 5; f <= 55; f += 10) fs.push_back(f);
  std::vector<StatePointResult> pts = sampleSweep(fs, as);
  pts[30] = failed(pts[30].frequency, pts[30].alpha_deg);
  pts.erase(pts.begin() + 100);  // a gap in the grid
  SweepFigureInfo info;
  info.title = "N = 2175, R = 12.5 \u03c3, A\u1d04 = 0.5 \u03c3, \u03b3 = 1.5\u00b0";
  info.subtitle = "period-averaged circulation after a 2 s transient, \u00b1 1 standard error";
  io::writePng(std::string(dir) + "/circulation.png", circulationFigure(pts, info).image());
  info.subtitle = "regime per state point; \u03c9\u209c = 0 where the tangential flow reverses";
  io::writePng(std::string(dir) + "/phase_diagram.png", phaseDiagram(pts, info).image());

  std::vector<double> fine_f;
  for (int k = 0; k < 15; ++k) fine_f.push_back(5 + 3.5 * k);
  const std::vector<StatePointResult> many = sampleSweep(fine_f, as);
  info.subtitle = "15 frequencies";
  io::writePng(std::string(dir) + "/circulation_many.png", circulationFigure(many, info).image());
  io::writePng(std::string(dir) + "/phase_diagram_fine.png", phaseDiagram(many, info).image());

  // Thumbnails: a disc whose colour follows omega_t on a grey ground.
  std::vector<Image> thumbs;
  for (const StatePointResult& p : pts) {
    Image t(160, 120, Rgba{90, 90, 96, 255});
    const Rgba c = analysis::colourMap("diverging", 0.5 + p.omega_t);
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x)
        if (std::hypot(x - 80, y - 60) < 50 + 8 * std::sin(0.1 * x)) t.set(x, y, c);
    thumbs.push_back(std::move(t));
  }
  thumbs[5] = Image();
  info.subtitle = "stroboscopic thumbnails";
  io::writePng(std::string(dir) + "/atlas.png", thumbnailAtlas(pts, thumbs, info).image());
}

}  // namespace
}  // namespace panflow::figures

namespace panflow::figures {
namespace {

// Thumbnails coloured by tracer bands get a key: one swatch per band in
// the band's colour in the legend column, none without bands.
TEST(ThumbnailAtlas, TracerBandsGetAKey) {
  const std::vector<StatePointResult> pts = {point(10, 0), point(20, 0, "gas")};
  const std::vector<Image> thumbs(pts.size(), Image(120, 90, Rgba{128, 128, 128, 255}));
  SweepFigureInfo info;
  info.title = "atlas";
  auto bandPixels = [&](const Image& image, int band) {
    const SweepFigureLayout l = atlasLayout(pts, thumbs, info);
    long n = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = l.legend.x; x < image.width; ++x)
        if (image.at(x, y) == analysis::bandColour(band)) ++n;
    return n;
  };
  const Image plain = thumbnailAtlas(pts, thumbs, info).image();
  info.atlas_tracer_bands = 5;
  const long before = textOverflows();
  const Image keyed = thumbnailAtlas(pts, thumbs, info).image();
  EXPECT_EQ(textOverflows(), before);
  for (int b = 0; b < 5; ++b) {
    EXPECT_EQ(bandPixels(plain, b), 0) << "band " << b;
    EXPECT_GE(bandPixels(keyed, b), 64) << "band " << b;  // at least an 8 x 8 swatch
  }
}

}  // namespace
}  // namespace panflow::figures
