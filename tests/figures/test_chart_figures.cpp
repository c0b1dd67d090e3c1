// The speed-against-accuracy chart and the stability map (chart_figures.hpp)
// on synthetic records: pixels where the layout says the data go.
// PANFLOW_RENDER_SAMPLES=<dir> also writes sample figures there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "panflow/analysis/method_comparison.hpp"
#include "panflow/core/error.hpp"
#include "panflow/figures/chart_figures.hpp"
#include "panflow/io/png.hpp"
#include "vector_check.hpp"

namespace panflow::figures {
namespace {

using analysis::ChartEntry;
using analysis::StabilityCell;

const Rgba kWhite{255, 255, 255, 255};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSigma = 0.0115;

void maybeWrite(const std::string& name, const Image& image) {
  if (const char* dir = std::getenv("PANFLOW_RENDER_SAMPLES"))
    io::writePng(std::string(dir) + "/" + name, image);
}
void maybeWrite(const std::string& name, const Canvas& canvas) {
  maybeWrite(name, canvas.image());
}

int colourDistance(Rgba a, Rgba b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}
bool isDark(Rgba c) {
  return c.r < 90 && c.g < 90 && c.b < 90;
}
bool isRed(Rgba c) {
  return c.r > 180 && c.g < 70 && c.b < 70;
}
bool isReddish(Rgba c) {
  return c.r >= 110 && c.r > c.g + 70 && c.r > c.b + 60;
}
int px(double v) {
  return static_cast<int>(std::lround(v));
}

// Any pixel of the (2r+1)^2 block about (x, y) satisfying pred.
template <class Pred>
bool anyNear(const Image& image, int x, int y, int r, Pred pred) {
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (pred(image.at(x + dx, y + dy))) return true;
  return false;
}

// Pixels of `colour` (within 6) inside rect r.
int countColour(const Image& image, const Rect& r, Rgba colour) {
  int n = 0;
  for (int y = r.y; y < r.bottom(); ++y)
    for (int x = r.x; x < r.right(); ++x) n += colourDistance(image.at(x, y), colour) <= 6;
  return n;
}

// Methods and statuses by their file names ("dem", "failed").
analysis::Method methodNamed(const std::string& name) {
  return analysis::parseName<analysis::Method>(name, "test", "method");
}

ChartEntry entry(const std::string& point, const std::string& setting, const std::string& method,
                 double cost, double e_t, double e_r, double e_h_m, double e_az) {
  ChartEntry e;
  e.point = point, e.setting = setting, e.method = methodNamed(method);
  e.frequency = point == "heap" ? 12 : 25.5;
  e.alpha_deg = point == "heap" ? 30 : 144;
  e.cost = cost;
  e.error_omega_t = e_t, e.error_omega_r = e_r, e.error_com_height = e_h_m,
  e.error_azimuth_deg = e_az;
  e.reference_se_omega_t = 0.01, e.reference_se_omega_r = 0.004,
  e.reference_se_com_height = 0.1 * kSigma, e.reference_se_azimuth_deg = 2;
  return e;
}

ChartEntry reference(const std::string& point, double cost) {
  ChartEntry e = entry(point, "event-driven reference", "event-driven", cost, 0, 0, 0, 0);
  e.is_reference = true;
  return e;
}

ChartEntry failedEntry(const std::string& point, const std::string& setting,
                       const std::string& method, double cost, FailureKind kind) {
  ChartEntry e = entry(point, setting, method, cost, 0.07, 0.03, 0.002, 4);
  e.status = analysis::RunStatus::Failed, e.failure_kind = kind;
  return e;
}

ChartFigureInfo chartInfo() {
  ChartFigureInfo info;
  info.title = "speed against accuracy";
  info.subtitle = "synthetic";
  info.sigma = kSigma;
  return info;
}

// Two state points, "toroidal" listed first (rows follow first appearance).
std::vector<ChartEntry> twoPoints() {
  return {
      reference("toroidal", 20),
      entry("toroidal", "ed tol 1e-6", "event-driven", 2, 0.05, 0.02, 0.3 * kSigma, 5),
      entry("toroidal", "dem dt = tc/10", "dem", 0.5, 0.10, 0.04, 0.6 * kSigma, 12),
      reference("heap", 10),
      entry("heap", "ed tol 1e-6", "event-driven", 1, 0.02, 0.012, 0.1 * kSigma, 3),
      entry("heap", "dem dt = tc/10", "dem", 0.3, 0.12, 0.002, 0.5 * kSigma, 20),
  };
}

// ---------------------------------------------------------------- chart

TEST(ChartFigure, RowsByFirstAppearanceAndSharedCostAxis) {
  const ChartFigureLayout l = chartLayout(twoPoints(), chartInfo());
  EXPECT_EQ(l.points, (std::vector<std::string>{"toroidal", "heap"}));
  EXPECT_EQ(l.settings, (std::vector<std::string>{"ed tol 1e-6", "dem dt = tc/10"}));
  ASSERT_EQ(l.panels.size(), 8u);
  // Columns line up, rows stack downwards, the legend sits right of all.
  for (int c = 0; c < kChartMeasures; ++c) {
    EXPECT_EQ(l.panels[c].plot.x, l.panels[4 + c].plot.x);
    EXPECT_EQ(l.panels[c].plot.w, l.panels[4 + c].plot.w);
    EXPECT_LT(l.panels[c].plot.bottom(), l.panels[4 + c].plot.y);
  }
  EXPECT_GT(l.legend.x, l.panels[3].plot.right());
  // x in log10(cost): one range for all, 1-2-5 ticks labelled as values.
  const PlotAxes& a = l.panel(0, ChartMeasure::OmegaT);
  EXPECT_LT(a.x_min, std::log10(0.3));
  EXPECT_GT(a.x_max, std::log10(20));
  const std::vector<double> ticks = a.xTicks();
  const std::vector<std::string> labels = a.xTickLabels();
  const auto one = std::find(labels.begin(), labels.end(), "1");
  ASSERT_NE(one, labels.end());
  EXPECT_NEAR(ticks[one - labels.begin()], 0.0, 1e-12);
  const auto ten = std::find(labels.begin(), labels.end(), "10");
  ASSERT_NE(ten, labels.end());
  EXPECT_NEAR(ticks[ten - labels.begin()], 1.0, 1e-12);
  // y from 0 (just above the frame) over every error and the band.
  for (const PlotAxes& p : l.panels) {
    EXPECT_LE(p.y_min, 0);
    EXPECT_GT(p.pixelY(0), p.plot.bottom() - 12);
  }
  EXPECT_GE(l.panel(1, ChartMeasure::Azimuth).y_max, 20);
  EXPECT_GE(l.panel(0, ChartMeasure::ComHeight).y_max, 0.6);  // sigma units
  EXPECT_LT(l.panel(0, ChartMeasure::ComHeight).y_max, 2);
  EXPECT_EQ(chartRowTitle(twoPoints()[0]), "toroidal (f = 25.5 Hz, \u03b1 = 144\u00b0)");
}

TEST(ChartFigure, MarkerAtItsCostAndErrorInTheRightPanelWithItsColour) {
  const std::vector<ChartEntry> entries = twoPoints();
  const ChartFigureInfo info = chartInfo();
  const ChartFigureLayout l = chartLayout(entries, info);
  const Image image = chartFigure(entries, info).image();
  const Rgba dem = chartSettingColour(1), ed = chartSettingColour(0);
  EXPECT_NE(dem, ed);

  // "dem dt = tc/10" at the heap point (row 1): omega_r error 0.002 at cost 0.3.
  const PlotAxes& heap_r = l.panel(1, ChartMeasure::OmegaR);
  const int x = px(heap_r.pixelX(std::log10(0.3))), y = px(heap_r.pixelY(0.002));
  EXPECT_LE(colourDistance(image.at(x, y), dem), 4);
  // The same spot of the toroidal row holds nothing of that colour: its
  // marker there is at error 0.04.
  const PlotAxes& tor_r = l.panel(0, ChartMeasure::OmegaR);
  EXPECT_GT(
      colourDistance(image.at(px(tor_r.pixelX(std::log10(0.3))), px(tor_r.pixelY(0.002))), dem),
      40);
  EXPECT_LE(
      colourDistance(image.at(px(tor_r.pixelX(std::log10(0.5))), px(tor_r.pixelY(0.04))), dem), 4);
  // Bed height in sigma units: 0.3 sigma at cost 2 for the event-driven setting.
  const PlotAxes& tor_h = l.panel(0, ChartMeasure::ComHeight);
  EXPECT_LE(colourDistance(image.at(px(tor_h.pixelX(std::log10(2))), px(tor_h.pixelY(0.3))), ed),
            4);
  // The reference: a dark star at its cost with error 0.
  const PlotAxes& tor_t = l.panel(0, ChartMeasure::OmegaT);
  EXPECT_TRUE(isDark(image.at(px(tor_t.pixelX(std::log10(20))), px(tor_t.pixelY(0)))));
  maybeWrite("chart_two_points.png", image);
}

TEST(ChartFigure, ReferenceBandSpansZeroToTwoStandardErrors) {
  const std::vector<ChartEntry> entries = twoPoints();
  const ChartFigureLayout l = chartLayout(entries, chartInfo());
  const Image image = chartFigure(entries, chartInfo()).image();
  testing::expectVectorFormatsMatchPng(chartFigure(entries, chartInfo()), "chart");
  // Left edge of the plot: no marker or line reaches there.
  for (const auto& [measure, two_se] :
       std::vector<std::pair<ChartMeasure, double>>{{ChartMeasure::OmegaT, 0.02},
                                                    {ChartMeasure::OmegaR, 0.008},
                                                    {ChartMeasure::ComHeight, 0.2},
                                                    {ChartMeasure::Azimuth, 4.0}}) {
    const PlotAxes& a = l.panel(0, measure);
    const int x = a.plot.x + 2;
    const double top = a.pixelY(two_se), zero = a.pixelY(0);
    ASSERT_GT(zero - top, 6) << "band too thin to test";
    EXPECT_EQ(image.at(x, px(top) + 2), kReferenceBandColour);
    EXPECT_EQ(image.at(x, px(0.5 * (top + zero))), kReferenceBandColour);
    EXPECT_EQ(image.at(x, px(zero) - 2), kReferenceBandColour);
    EXPECT_EQ(image.at(x, px(top) - 3), kWhite);
    EXPECT_EQ(image.at(x, px(zero) + 3), kWhite);  // below 0, still inside the plot
  }
}

TEST(ChartFigure, FailedEntriesDrawNoMarkerButAreListed) {
  std::vector<ChartEntry> entries = twoPoints();
  // A setting that only failed, and a failed repeat of a drawn one.
  entries.push_back(failedEntry("toroidal", "dem dt = tc/5", "dem", 0.2, FailureKind::Overlap));
  entries.push_back(failedEntry("heap", "ed tol 1e-6", "event-driven", 6, FailureKind::Storm));
  const ChartFigureLayout l = chartLayout(entries, chartInfo());
  const Image image = chartFigure(entries, chartInfo()).image();
  ASSERT_EQ(l.settings.size(), 3u);
  EXPECT_EQ(l.settings[2], "dem dt = tc/5");
  // No pixel of the failed-only setting's colour in any panel.
  for (const PlotAxes& a : l.panels)
    EXPECT_EQ(countColour(image, a.plot, chartSettingColour(2)), 0);
  // Nothing at the failed repeat's (cost, error) in the heap omega_t panel.
  const PlotAxes& a = l.panel(1, ChartMeasure::OmegaT);
  EXPECT_FALSE(anyNear(image, px(a.pixelX(std::log10(6))), px(a.pixelY(0.07)), 3,
                       [](Rgba c) { return colourDistance(c, chartSettingColour(0)) <= 30; }));
  // The legend lists them in grey text.
  EXPECT_GT(countColour(image, l.legend, Rgba{150, 150, 150, 255}), 20);
}

TEST(ChartFigure, RegimeDiffersGetsARedOutline) {
  std::vector<ChartEntry> entries = twoPoints();
  entries[2].same_regime = false;  // dem at the toroidal point
  const ChartFigureLayout l = chartLayout(entries, chartInfo());
  const Image image = chartFigure(entries, chartInfo()).image();
  for (int c = 0; c < kChartMeasures; ++c) {
    const ChartMeasure m = static_cast<ChartMeasure>(c);
    const PlotAxes& a = l.panel(0, m);
    const double err = chartError(entries[2], m, kSigma);
    // The outline lies 2.2 to 4.6 px outside the marker (half side 0.89 x 6).
    const int x = px(a.pixelX(std::log10(0.5)) + 5.34 + 3.4), y = px(a.pixelY(err));
    EXPECT_TRUE(isRed(image.at(x, y))) << c;
    // The event-driven marker of the same point has none.
    const double err_ed = chartError(entries[1], m, kSigma);
    EXPECT_FALSE(
        anyNear(image, px(a.pixelX(std::log10(2)) + 6 + 3.4), px(a.pixelY(err_ed)), 1, isRed))
        << c;
  }
}

TEST(ChartFigure, ParetoFrontJoinsTheNonDominatedPointsOnly) {
  // In omega_t: A (1, 0.5), C (2, 0.6) dominated by A, B (4, 0.1), and the
  // reference (20, 0). Front: A, B, reference.
  std::vector<ChartEntry> entries = {
      reference("toroidal", 20),
      entry("toroidal", "A", "event-driven", 1, 0.5, 0.01, 0, 0),
      entry("toroidal", "C", "dem", 2, 0.6, kNaN, 0, 0),
      entry("toroidal", "B", "dem", 4, 0.1, 0.01, 0, 0),
  };
  const ChartFigureLayout l = chartLayout(entries, chartInfo());
  const Image image = chartFigure(entries, chartInfo()).image();
  const PlotAxes& a = l.panel(0, ChartMeasure::OmegaT);
  auto at = [&](double cost, double err) {
    return std::pair<double, double>{a.pixelX(std::log10(cost)), a.pixelY(err)};
  };
  const auto [ax, ay] = at(1, 0.5);
  const auto [bx, by] = at(4, 0.1);
  const auto [rx, ry] = at(20, 0);
  const auto [cx, cy] = at(2, 0.6);
  EXPECT_TRUE(anyNear(image, px(0.5 * (ax + bx)), px(0.5 * (ay + by)), 1, isDark));
  EXPECT_TRUE(anyNear(image, px(0.5 * (bx + rx)), px(0.5 * (by + ry)), 1, isDark));
  // Between the segments' ends there is no line but on them: off the segment
  // by 10 px nothing dark.
  EXPECT_FALSE(anyNear(image, px(0.5 * (ax + bx)), px(0.5 * (ay + by)) - 10, 1, isDark));
  // C (setting index 1) is drawn, with no line through it: a ring 11 px out
  // is background.
  EXPECT_LE(colourDistance(image.at(px(cx), px(cy)), chartSettingColour(1)), 4);
  for (int k = 0; k < 24; ++k) {
    const double t = k * 2 * 3.14159265358979 / 24;
    const Rgba c = image.at(px(cx + 11 * std::cos(t)), px(cy + 11 * std::sin(t)));
    EXPECT_FALSE(isDark(c)) << k;
  }
  // C's omega_r error is NaN: no marker of its colour in that panel, B's
  // marker (its own colour) still there.
  const PlotAxes& r = l.panel(0, ChartMeasure::OmegaR);
  EXPECT_GT(countColour(image, a.plot, chartSettingColour(1)), 30);
  EXPECT_EQ(countColour(image, r.plot, chartSettingColour(1)), 0);
  EXPECT_GT(countColour(image, r.plot, chartSettingColour(2)), 30);
}

TEST(ChartPareto, NonDominatedPointsSortedByCost) {
  const std::vector<double> cost = {1, 2, 4, 20, 3, kNaN, 4};
  const std::vector<double> error = {0.5, 0.6, 0.1, 0, 0.1, 0, 0.1};
  EXPECT_EQ(paretoFront(cost, error), (std::vector<int>{0, 4, 3}));
  EXPECT_TRUE(paretoFront({}, {}).empty());
}

TEST(ChartFigure, RejectsWhatItCannotDraw) {
  EXPECT_THROW(chartLayout({}, chartInfo()), Error);
  EXPECT_THROW(chartLayout({failedEntry("p", "s", "dem", 1, FailureKind::Storm)}, chartInfo()),
               Error);
  ChartFigureInfo narrow = chartInfo();
  narrow.width = 300;
  EXPECT_THROW(chartLayout(twoPoints(), narrow), Error);
  ChartFigureInfo fixed = chartInfo();
  fixed.height = 900;
  const Image image = chartFigure(twoPoints(), fixed).image();
  EXPECT_EQ(image.height, 900);
  EXPECT_EQ(image.width, fixed.width);
}

// ---------------------------------------------------------------- stability map

StabilityCell cell(double f, const std::string& setting, const std::string& method,
                   const std::string& status, std::optional<FailureKind> kind = std::nullopt) {
  StabilityCell c;
  c.frequency = f, c.setting = setting, c.method = methodNamed(method);
  c.status = analysis::parseName<analysis::StabilityStatus>(status, "test", "status");
  c.failure_kind = kind;
  return c;
}

std::vector<StabilityCell> smallMap() {
  // Frequencies unsorted; "ed e_b = 0.9" comes after the DEM setting but
  // belongs to the event-driven group; (ed 0.9, 30 Hz) is missing.
  return {
      cell(30, "ed e_b = 0.5", "event-driven", "valid"),
      cell(10, "ed e_b = 0.5", "event-driven", "valid"),
      cell(20, "ed e_b = 0.5", "event-driven", "failed", FailureKind::Storm),
      cell(10, "dem dt = tc/10", "dem", "valid"),
      cell(30, "dem dt = tc/10", "dem", "slow"),
      cell(20, "dem dt = tc/10", "dem", "failed", FailureKind::Overlap),
      cell(10, "ed e_b = 0.9", "event-driven", "failed", FailureKind::Energy),
      cell(20, "ed e_b = 0.9", "event-driven", "valid"),
  };
}

// The longest titles the chart and stability commands write (chart.cpp,
// stability.cpp): every text whole (wrapped, never cut) and inside.
TEST(ChartLayout, LongestRealLabelsFitWithoutCutting) {
  const long before = textOverflows();
  ChartFigureInfo info = chartInfo();
  info.title = "Speed against accuracy: errors against a 3x longer exact run";
  info.subtitle =
      "large_15000_with_a_long_name: N = 15000, 12.5 s of drive per run; band: the reference's "
      "own \u00b12 SE";
  const Canvas chart = chartFigure(twoPoints(), info);
  StabilityMapInfo map_info;
  map_info.title = "Where methods fail";
  map_info.subtitle =
      "large_15000_with_a_long_name: N = 15000, 1.5 s of drive per run; slow: more than 3000 "
      "events per particle per simulated second";
  const Canvas map = stabilityMap(smallMap(), map_info);
  EXPECT_EQ(textOverflows(), before) << "a text reached outside its figure";
  EXPECT_GT(chart.height(), 0);
  EXPECT_GT(map.height(), 0);
}

TEST(StabilityMap, RowsGroupedByMethodAndColumnsByFrequency) {
  StabilityMapInfo info;
  info.title = "where methods fail";
  const StabilityMapLayout l = stabilityLayout(smallMap(), info);
  EXPECT_EQ(l.frequencies, (std::vector<double>{10, 20, 30}));
  ASSERT_EQ(l.rows.size(), 5u);
  EXPECT_TRUE(l.rows[0].header());
  EXPECT_EQ(l.rows[0].method, analysis::Method::EventDriven);
  EXPECT_EQ(l.rows[1].setting, "ed e_b = 0.5");
  EXPECT_EQ(l.rows[2].setting, "ed e_b = 0.9");
  EXPECT_TRUE(l.rows[3].header());
  EXPECT_EQ(l.rows[3].method, analysis::Method::Dem);
  EXPECT_EQ(l.rows[4].setting, "dem dt = tc/10");
  // Rows top-down, columns left to right, cells tiling the plot.
  for (int r = 1; r < 5; ++r) EXPECT_EQ(l.cell(r, 0).y, l.cell(r - 1, 0).bottom());
  for (int c = 1; c < 3; ++c) EXPECT_EQ(l.cell(1, c).x, l.cell(1, c - 1).right());
  EXPECT_EQ(l.cell(0, 0).y, l.axes.plot.y);
  EXPECT_EQ(l.cell(4, 2).right(), l.axes.plot.right());
  // Row labels: the settings, top-down (PlotAxes holds them bottom-up).
  std::vector<std::string> labels = l.axes.yTickLabels();
  std::reverse(labels.begin(), labels.end());
  EXPECT_EQ(labels, (std::vector<std::string>{"ed e_b = 0.5", "ed e_b = 0.9", "dem dt = tc/10"}));
  EXPECT_EQ(l.axes.xTickLabels(), (std::vector<std::string>{"10", "20", "30"}));
  EXPECT_EQ(l.cellIndex(1, 1), 2);
  EXPECT_EQ(l.cellIndex(2, 2), -1);
  EXPECT_EQ(l.rowOf(analysis::Method::Dem, "dem dt = tc/10"), 4);
}

TEST(StabilityMap, CellsFilledByStatus) {
  StabilityMapInfo info;
  info.title = "where methods fail";
  info.subtitle = "synthetic";
  const StabilityMapLayout l = stabilityLayout(smallMap(), info);
  const Image image = stabilityMap(smallMap(), info).image();
  testing::expectVectorFormatsMatchPng(stabilityMap(smallMap(), info), "stability");
  // A corner of the cell, clear of the code text in its middle.
  auto corner = [&](int r, int c) {
    const Rect k = l.cell(r, c);
    return image.at(k.x + 3, k.y + 3);
  };
  auto centre = [&](int r, int c) {
    const Rect k = l.cell(r, c);
    return image.at(k.x + k.w / 2, k.y + k.h / 2);
  };
  const Rgba green = stabilityColour(StabilityStatus::Valid);
  const Rgba amber = stabilityColour(StabilityStatus::Slow);
  EXPECT_EQ(corner(1, 0), green);        // ed 0.5 at 10 Hz
  EXPECT_EQ(corner(1, 2), green);        // ed 0.5 at 30 Hz
  EXPECT_TRUE(isReddish(corner(1, 1)));  // ed 0.5 at 20 Hz: storm
  EXPECT_TRUE(isReddish(corner(2, 0)));  // ed 0.9 at 10 Hz: energy
  EXPECT_EQ(corner(2, 1), green);
  EXPECT_EQ(centre(2, 2), kWhite);       // missing
  EXPECT_EQ(corner(4, 2), amber);        // dem at 30 Hz: slow
  EXPECT_TRUE(isReddish(corner(4, 1)));  // overlap
  EXPECT_EQ(corner(4, 0), green);
  // Failure kinds get shades of their own, and a code written in the cell.
  EXPECT_NE(corner(1, 1), corner(4, 1));
  const Rect storm = l.cell(1, 1);
  int light = 0;
  for (int y = storm.y; y < storm.bottom(); ++y)
    for (int x = storm.x + 4; x < storm.right() - 4; ++x)
      light +=
          colourDistance(image.at(x, y), kWhite) < 60 && y > storm.y + 3 && y < storm.bottom() - 3;
  EXPECT_GT(light, 10);
  // The method headers: a light band, not a cell colour.
  const Rgba band = corner(3, 0);
  EXPECT_NE(band, kWhite);
  EXPECT_LT(colourDistance(band, Rgba{236, 236, 236, 255}), 8);
  maybeWrite("stability_small.png", image);
}

TEST(StabilityMap, FailureCodesShortenToFit) {
  const Font& font = figureFont();
  EXPECT_EQ(failureCode(font, FailureKind::Overlap, 15, 1000), "overlap");
  EXPECT_EQ(failureCode(font, FailureKind::Overlap, 15, font.width("ovl", 15)), "ovl");
  EXPECT_EQ(failureCode(font, FailureKind::Energy, 15, font.width("enrg", 15)), "enrg");
  EXPECT_EQ(failureCode(font, FailureKind::Budget, 15, font.width("bud", 15)), "bud");
  EXPECT_EQ(failureCode(font, FailureKind::Budget, 15, 1), "");
  EXPECT_EQ(failureCode(font, std::nullopt, 15, font.width("fail", 15)), "fail");
  EXPECT_TRUE(isReddish(stabilityColour(StabilityStatus::Failed, FailureKind::Nan)));
  EXPECT_TRUE(isReddish(stabilityColour(StabilityStatus::Failed, FailureKind::Escape)));
  EXPECT_TRUE(isReddish(stabilityColour(StabilityStatus::Failed, FailureKind::Grid)));
  EXPECT_THROW(stabilityLayout({}, {}), Error);
}

// ---------------------------------------------------------------- samples

TEST(ChartSamples, WritesSampleFigures) {
  if (!std::getenv("PANFLOW_RENDER_SAMPLES"))
    GTEST_SKIP() << "set PANFLOW_RENDER_SAMPLES=<dir> to write sample figures";
  struct Point {
    std::string name;
    double f, alpha, ref_cost;
  };
  const std::vector<Point> points = {
      {"toroidal inward", 25.5, 144, 40}, {"heap", 12, 30, 15}, {"gas", 50, 90, 80}};
  struct Setting {
    std::string name, method;
    double cost_factor, error_scale;
  };
  const std::vector<Setting> settings = {
      {"event-driven root tol 1e-4", "event-driven", 0.08, 1.6},
      {"event-driven root tol 1e-6", "event-driven", 0.2, 0.6},
      {"event-driven root tol 1e-8", "event-driven", 0.5, 0.2},
      {"dem dt = tc/5", "dem", 0.01, 4.0},
      {"dem dt = tc/10", "dem", 0.02, 1.8},
      {"dem dt = tc/20", "dem", 0.04, 0.9},
      {"dem dt = tc/50", "dem", 0.1, 0.5},
  };
  std::vector<ChartEntry> entries;
  for (std::size_t p = 0; p < points.size(); ++p) {
    ChartEntry ref = reference(points[p].name, points[p].ref_cost);
    ref.frequency = points[p].f, ref.alpha_deg = points[p].alpha;
    ref.setting = "event-driven reference (root tol 1e-10, 200 s)";
    entries.push_back(ref);
    for (std::size_t s = 0; s < settings.size(); ++s) {
      const double k = settings[s].error_scale * (1 + 0.3 * std::sin(3.0 * p + s));
      ChartEntry e = entry(points[p].name, settings[s].name, settings[s].method,
                           points[p].ref_cost * settings[s].cost_factor * (1 + 0.2 * p), 0.012 * k,
                           0.005 * k, 0.15 * k * kSigma, 3 * k);
      e.frequency = points[p].f, e.alpha_deg = points[p].alpha;
      if (p == 2 && s == 3)
        e.status = analysis::RunStatus::Failed, e.failure_kind = FailureKind::Overlap;
      if (p == 2 && s == 0)
        e.status = analysis::RunStatus::Failed, e.failure_kind = FailureKind::Storm;
      if (p == 0 && s == 4) e.same_regime = false;
      if (p == 1 && s == 1) e.error_azimuth_deg = kNaN;
      entries.push_back(e);
    }
  }
  ChartFigureInfo info = chartInfo();
  info.title = "Speed against accuracy (N = 2175, A = 0.5 \u03c3, \u03b3 = 1.5\u00b0)";
  info.subtitle = "absolute error against the exact event-driven reference; cost in wall s per s";
  maybeWrite("chart_three_points.png", chartFigure(entries, info));
  std::vector<ChartEntry> one(entries.begin(), entries.begin() + 1 + settings.size());
  maybeWrite("chart_one_point.png", chartFigure(one, info));

  std::vector<StabilityCell> cells;
  const std::vector<double> fs = {5, 10, 15, 20, 25.5, 30, 40, 55};
  const FailureKind kinds[] = {FailureKind::Storm, FailureKind::Overlap, FailureKind::Energy,
                               FailureKind::Escape, FailureKind::Nan};
  for (std::size_t s = 0; s < settings.size(); ++s)
    for (std::size_t i = 0; i < fs.size(); ++i) {
      if (s == 2 && i == 7) continue;  // not run
      std::string status = "valid";
      std::optional<FailureKind> kind;
      if (settings[s].method == "event-driven" && fs[i] >= 40 && s == 0) status = "slow";
      if (settings[s].method == "dem" && s == 3 && i >= 5) status = "failed", kind = kinds[i % 5];
      if (settings[s].method == "event-driven" && s == 1 && i == 7)
        status = "failed", kind = FailureKind::Storm;
      if (s == 4 && i == 0) status = "failed", kind = FailureKind::Escape;
      StabilityCell c = cell(fs[i], settings[s].name, settings[s].method, status, kind);
      cells.push_back(c);
    }
  StabilityMapInfo map_info;
  map_info.title = "Where the methods fail (N = 2175)";
  map_info.subtitle = "\u03b1 = 144\u00b0, 20 s per run";
  maybeWrite("stability_map.png", stabilityMap(cells, map_info));
}

}  // namespace
}  // namespace panflow::figures
