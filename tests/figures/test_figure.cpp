// CPU paper figures (figure.hpp): axes layout and ticks, arrow fields, scalar
// maps, contours, contact-zone markers, whole figures.
// PANFLOW_RENDER_SAMPLES=<dir> also writes sample figures there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "panflow/analysis/colour_maps.hpp"
#include "panflow/analysis/contours.hpp"
#include "panflow/analysis/fields.hpp"
#include "panflow/core/error.hpp"
#include "panflow/core/types.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/io/png.hpp"
#include "vector_check.hpp"

namespace panflow::figures {
namespace {

constexpr double kSigma = 0.0115;
constexpr double kR = 12.5 * kSigma;
constexpr double kTwoPiTest = 2 * kPi;
const Rgba kWhite{255, 255, 255, 255};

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

bool isInk(Rgba c, int threshold = 40) {
  return colourDistance(c, kWhite) > threshold;
}

// A field on an nx x ny grid of sigma cells with lower-left corner (x0, y0) [m].
analysis::VectorField vectorField(int nx, int ny, double x0, double y0) {
  analysis::VectorField f;
  f.grid = {nx, ny, x0, y0, kSigma, kSigma};
  f.u.assign(f.grid.size(), std::nan(""));
  f.v.assign(f.grid.size(), std::nan(""));
  f.count.assign(f.grid.size(), 0);
  f.frames = 400;
  f.u_name = "vx", f.v_name = "vy";
  return f;
}

Axes plainAxes(int w, int h, double x0, double x1, double y0, double y1, AxesLayoutOptions o = {}) {
  return Axes::layout({0, 0, w, h}, x0, x1, y0, y1, kSigma, o);
}

// The bottom-layer velocity of a toroidal bed, seen from above: rotation with
// the pan plus an inward drift, empty outside the pan.
analysis::VectorField bottomField() {
  analysis::VectorField f;
  f.grid = analysis::FieldGrid::centred(kR + 0.5 * kSigma, kSigma);
  f.u.assign(f.grid.size(), std::nan(""));
  f.v.assign(f.grid.size(), std::nan(""));
  f.count.assign(f.grid.size(), 0);
  f.u_name = "vx", f.v_name = "vy";
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.006);
  for (int j = 0; j < f.grid.ny; ++j)
    for (int i = 0; i < f.grid.nx; ++i) {
      const double x = f.grid.centreX(i), y = f.grid.centreY(j), r = std::hypot(x, y);
      if (r > kR - 0.5 * kSigma) continue;
      const std::size_t k = i + f.grid.nx * j;
      const double rho = r / kR;
      const double wt = 0.9 * (1 - 0.6 * rho);        // rad/s
      const double vr = -0.08 * std::sin(kPi * rho);  // inward along the bottom
      const double c = r > 0 ? x / r : 1, s = r > 0 ? y / r : 0;
      f.u[k] = -wt * y + vr * c + noise(rng);
      f.v[k] = wt * x + vr * s + noise(rng);
      f.count[k] = 300 + static_cast<int>(200 * rho);
    }
  return f;
}

// The vertical cross-section: two counter-rotating rolls (outward at the top,
// inward along the bottom), empty above the bed.
analysis::VectorField slabField() {
  const double H = 2.8 * kSigma;
  analysis::VectorField f;
  const int nx = 25, ny = 10;
  f.grid = {nx, ny, -kR, -kSigma, 2 * kR / nx, kSigma};
  f.u.assign(f.grid.size(), std::nan(""));
  f.v.assign(f.grid.size(), std::nan(""));
  f.count.assign(f.grid.size(), 0);
  f.x_name = "s", f.y_name = "z", f.u_name = "vs", f.v_name = "vz";
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double s = f.grid.centreX(i), z = f.grid.centreY(j);
      const double surface = H + 1.5 * kSigma * std::pow(std::abs(s) / kR, 2);
      if (z < 0 || z > surface) continue;
      const std::size_t k = i + nx * j;
      // Stream function psi = sin(pi |s| / R) sin(pi z / surface), mirrored.
      const double a = kPi * std::abs(s) / kR, b = kPi * z / surface, sign = s >= 0 ? 1 : -1;
      f.u[k] = -sign * 0.05 * std::sin(a) * std::cos(b) * (kPi / surface) * kSigma * 3;
      f.v[k] = 0.05 * std::cos(a) * std::sin(b) * (kPi / kR) * kSigma * 3 + 0.002;
      f.count[k] = 200;
    }
  return f;
}

// A contact-zone pressure map with a hot spot at azimuth 40 degrees.
analysis::ScalarField pressureField(double peak_azimuth) {
  analysis::ScalarField f;
  f.grid = analysis::FieldGrid::centred(kR, kSigma);
  f.value.assign(f.grid.size(), 0);
  f.count.assign(f.grid.size(), 0);
  f.value_name = "pressure";
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 2.0);
  const double px = 8.5 * kSigma * std::cos(peak_azimuth),
               py = 8.5 * kSigma * std::sin(peak_azimuth);
  for (int j = 0; j < f.grid.ny; ++j)
    for (int i = 0; i < f.grid.nx; ++i) {
      const double x = f.grid.centreX(i), y = f.grid.centreY(j);
      if (std::hypot(x, y) > kR - 0.5 * kSigma) continue;
      const std::size_t k = i + f.grid.nx * j;
      const double d2 = (std::pow(x - px, 2) + std::pow(y - py, 2)) / std::pow(4.5 * kSigma, 2);
      const double ring = std::exp(-std::pow((std::hypot(x, y) - 8 * kSigma) / (5 * kSigma), 2));
      f.value[k] = std::max(0.0, 60 + 140 * std::exp(-d2) + 40 * ring + noise(rng));
      f.count[k] = 500;
    }
  return f;
}

// ---------------------------------------------------------------- axes

TEST(FigureAxes, EqualAspectAndDataToPixel) {
  const Axes a = plainAxes(900, 600, -13, 13, -1, 9);
  EXPECT_NEAR(a.plot.w / 26.0, a.plot.h / 10.0, 0.2);  // one scale, both directions
  EXPECT_DOUBLE_EQ(a.pixelX(-13), a.plot.x - 0.5);
  EXPECT_DOUBLE_EQ(a.pixelY(-1), a.plot.bottom() - 0.5);
  EXPECT_NEAR(a.pixelX(13), a.plot.right() - 0.5, 1.0);
  EXPECT_NEAR(a.pixelY(9), a.plot.y - 0.5, 1.0);
  EXPECT_NEAR(a.dataX(a.pixelX(3.3)), 3.3, 1e-12);
  EXPECT_NEAR(a.dataY(a.pixelY(-0.7)), -0.7, 1e-12);
  // Field coordinates are metres, shown in sigma.
  EXPECT_DOUBLE_EQ(a.fieldPixelX(2 * kSigma), a.pixelX(2));
  EXPECT_TRUE(a.plot.x >= 0 && a.plot.right() <= 900 && a.plot.y >= 0 && a.plot.bottom() <= 600);
  EXPECT_THROW(plainAxes(900, 600, 1, 1, 0, 1), Error);
  EXPECT_THROW(Axes::layout({0, 0, 900, 600}, 0, 1, 0, 1, 0.0), Error);
}

TEST(FigureAxes, TicksAtTheirDataPositions) {
  AxesLayoutOptions o;
  o.title = "ticks";
  const Axes a = plainAxes(1000, 1000, -13, 13, -13, 13, o);
  const std::vector<double> want = {-10, -5, 0, 5, 10};
  ASSERT_EQ(a.xTicks(), want);
  ASSERT_EQ(a.yTicks(), want);
  Canvas img(Image(1000, 1000));
  clearFigure(img);
  drawAxes(img, a);
  maybeWrite("figure_axes.png", img);
  const int f = a.style.frame_px;
  for (double v : want) {
    const int c = static_cast<int>(std::lround(a.pixelX(v)));
    const int below = a.plot.bottom() + f + a.style.tick_length / 2;
    EXPECT_EQ(img.pixel(c, below), a.style.frame) << "x tick " << v;
    EXPECT_EQ(img.pixel(c + 6, below), kWhite) << "no tick beside " << v;
    const int r = static_cast<int>(std::lround(a.pixelY(v)));
    const int left = a.plot.x - f - 1 - a.style.tick_length / 2;
    EXPECT_EQ(img.pixel(left, r), a.style.frame) << "y tick " << v;
    EXPECT_EQ(img.pixel(left, r + 6), kWhite) << "no tick beside " << v;
    // The tick label just below: ink within half a label width of the tick.
    bool label = false;
    for (int y = below + a.style.tick_length; y < below + a.style.tick_length + 30; ++y)
      for (int x = c - 12; x <= c + 12; ++x) label = label || isInk(img.pixel(x, y));
    EXPECT_TRUE(label) << "label of x tick " << v;
  }
  // The frame surrounds the plot without covering it.
  EXPECT_EQ(img.pixel(a.plot.x - 1, a.plot.y + 50), a.style.frame);
  EXPECT_EQ(img.pixel(a.plot.x, a.plot.y + 50), kWhite);
  EXPECT_EQ(img.pixel(a.plot.right(), a.plot.y + 50), a.style.frame);
  EXPECT_EQ(img.pixel(a.plot.right() - 1, a.plot.y + 50), kWhite);
}

TEST(FigureAxes, TitleAndLabelsInsideTheImage) {
  AxesLayoutOptions o;
  o.title = "f = 25.5 Hz, \u03b1 = 144\u00b0 \u2014 bottom-layer velocity";
  o.subtitle = "mean over 400 snapshots 1 ms apart";
  o.colour_bar = true;
  o.colour_min = 0, o.colour_max = 0.3, o.colour_label = "speed |v| [m/s]";
  const int w = 1200, h = Axes::fittedHeight(w, -13, 13, -13, 13, o);
  const Axes a = Axes::layout({0, 0, w, h}, -13, 13, -13, 13, kSigma, o);
  EXPECT_LE(std::abs(a.plot.w - a.plot.h), 2);
  Canvas img(Image(w, h));
  clearFigure(img);
  drawAxes(img, a);
  drawFigureColourBar(img, a, "viridis", 0, 0.3, o.colour_label);
  // Title ink: rows above the frame, inside the image, not touching its edges.
  int x0 = w, x1 = -1, y0 = h, y1 = -1;
  // (The colour bar's top tick label reaches above the plot: stop short of it.)
  for (int y = 0; y < a.plot.y - 14; ++y)
    for (int x = 0; x < w; ++x)
      if (isInk(img.pixel(x, y)))
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  ASSERT_GE(x1, 0) << "no title ink";
  EXPECT_GE(y0, 4);
  EXPECT_GE(x0, 4);
  EXPECT_LT(x1, w - 4);
  EXPECT_GT(x1 - x0, 300);  // the whole line, not an ellipsis
  // Centred over the plot.
  EXPECT_NEAR((x0 + x1) / 2.0, a.plot.x + a.plot.w / 2.0, 30);
  // Colour bar right of the plot, inside the image.
  ASSERT_FALSE(a.colour_bar.empty());
  EXPECT_GT(a.colour_bar.x, a.plot.right());
  EXPECT_LT(a.colour_bar.right(), w);
  EXPECT_EQ(img.pixel(a.colour_bar.x + 5, a.colour_bar.bottom() - 1),
            analysis::colourMap("viridis", 0));
  // Ink in every margin: x label below, y label left, nothing outside the image.
  bool left = false, below = false;
  for (int y = a.plot.y; y < a.plot.bottom(); ++y)
    for (int x = 0; x < 30; ++x) left = left || isInk(img.pixel(x, y));
  for (int y = h - 45; y < h; ++y)
    for (int x = a.plot.x; x < a.plot.right(); ++x) below = below || isInk(img.pixel(x, y));
  EXPECT_TRUE(left) << "y label";
  EXPECT_TRUE(below) << "x label";
  maybeWrite("figure_title.png", img);
}

// ---------------------------------------------------------------- arrows

TEST(FigureArrows, ArrowsWhereTheFieldHasSamplesOnly) {
  analysis::VectorField f = vectorField(8, 8, -4 * kSigma, -4 * kSigma);
  // Checkerboard of filled cells, plus a filled cell below the minimum count.
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) {
      const std::size_t k = i + 8 * j;
      if ((i + j) % 2 == 0) {
        f.u[k] = 0.05 * std::cos(0.7 * k), f.v[k] = 0.05 * std::sin(0.7 * k), f.count[k] = 10;
      }
    }
  f.u[1 + 8 * 0] = 0.05, f.v[1 + 8 * 0] = 0, f.count[1 + 8 * 0] = 1;  // (1, 0): too few samples
  const Axes a = plainAxes(800, 800, -4, 4, -4, 4);
  Canvas img(Image(800, 800));
  clearFigure(img);
  ArrowStyle st;
  st.length = ArrowLength::Fixed;
  st.min_count = 2;
  const ArrowFieldResult res = drawArrowField(img, a, f, st);
  maybeWrite("figure_arrows_checker.png", img);
  EXPECT_EQ(res.arrows, 32);
  const double cell = a.scale;  // pixels per sigma = per cell
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) {
      const double cx = a.fieldPixelX(f.grid.centreX(i)), cy = a.fieldPixelY(f.grid.centreY(j));
      const std::size_t k = i + 8 * j;
      const Rgba want = analysis::colourMap("viridis", std::hypot(f.u[k], f.v[k]) / res.colour_max);
      int ink = 0, near_colour = 0;
      for (int y = static_cast<int>(cy - cell / 2 + 1); y <= cy + cell / 2 - 1; ++y)
        for (int x = static_cast<int>(cx - cell / 2 + 1); x <= cx + cell / 2 - 1; ++x) {
          if (img.pixel(x, y) != kWhite) ++ink;
          if ((i + j) % 2 == 0 && colourDistance(img.pixel(x, y), want) <= 3) ++near_colour;
        }
      if ((i + j) % 2 == 0) {
        EXPECT_GT(near_colour, 20) << "arrow in cell " << i << "," << j;
      } else {
        EXPECT_EQ(ink, 0) << "empty cell " << i << "," << j << " was drawn on";
      }
    }
}

TEST(FigureArrows, RightwardFieldHasHeadsRightOfCentre) {
  analysis::VectorField f = vectorField(6, 4, -3 * kSigma, -2 * kSigma);
  for (std::size_t k = 0; k < f.grid.size(); ++k) f.u[k] = 0.1, f.v[k] = 0, f.count[k] = 5;
  const Axes a = plainAxes(900, 700, -3, 3, -2, 2);
  for (ArrowLength mode : {ArrowLength::Fixed, ArrowLength::Magnitude}) {
    Canvas img(Image(900, 700));
    clearFigure(img);
    ArrowStyle st;
    st.length = mode;
    st.by_magnitude = false;
    drawArrowField(img, a, f, st);
    const double cell = a.scale;
    const double len = mode == ArrowLength::Fixed ? st.fixed_cells * cell : st.typical_cells * cell;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 6; ++i) {
        const double cx = a.fieldPixelX(f.grid.centreX(i)), cy = a.fieldPixelY(f.grid.centreY(j));
        // Vertical ink extent near each end: the head (wide) must be on the right.
        auto extent = [&](double x) {
          int n = 0;
          for (int y = static_cast<int>(cy - cell / 2); y <= cy + cell / 2; ++y)
            if (isInk(img.pixel(static_cast<int>(std::lround(x)), y), 100)) ++n;
          return n;
        };
        const int right = extent(cx + 0.32 * len), left = extent(cx - 0.32 * len);
        EXPECT_GE(right, left + 4)
            << "cell " << i << "," << j << " right " << right << " left " << left;
        // Ink at the centre (the shaft) and nothing beyond the tip.
        EXPECT_GT(extent(cx), 0);
        const double cap = std::max(1.3, cell / 18) / 2 + 2;  // the shaft's round cap
        EXPECT_EQ(extent(cx + 0.5 * len + 3), 0);
        EXPECT_EQ(extent(cx - 0.5 * len - cap), 0);
      }
  }
}

TEST(FigureArrows, UpwardFieldPointsUpAndDiagonalsFollowTheComponents) {
  // y is up in the figure: v > 0 puts the head above the cell centre.
  analysis::VectorField f = vectorField(3, 3, -1.5 * kSigma, -1.5 * kSigma);
  for (std::size_t k = 0; k < f.grid.size(); ++k) f.u[k] = 0, f.v[k] = 0.1, f.count[k] = 5;
  f.u[0] = 0.1, f.v[0] = -0.1;  // cell (0, 0): towards the lower right
  const Axes a = plainAxes(600, 600, -1.5, 1.5, -1.5, 1.5);
  Canvas img(Image(600, 600));
  clearFigure(img);
  ArrowStyle st;
  st.length = ArrowLength::Fixed;
  st.by_magnitude = false;
  drawArrowField(img, a, f, st);
  maybeWrite("figure_arrows_up.png", img);
  const double cell = a.scale, len = st.fixed_cells * cell;
  auto width = [&](double x, double y, bool horizontal) {
    int n = 0;
    for (int d = static_cast<int>(-cell / 2); d <= cell / 2; ++d) {
      const int px = static_cast<int>(std::lround(horizontal ? x + d : x)),
                py = static_cast<int>(std::lround(horizontal ? y : y + d));
      if (isInk(img.pixel(px, py), 100)) ++n;
    }
    return n;
  };
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      if (i == 0 && j == 0) continue;
      const double cx = a.fieldPixelX(f.grid.centreX(i)), cy = a.fieldPixelY(f.grid.centreY(j));
      // Rows above the centre (smaller y) carry the head.
      EXPECT_GE(width(cx, cy - 0.32 * len, true), width(cx, cy + 0.32 * len, true) + 4)
          << i << "," << j;
    }
  // The diagonal arrow: ink towards the lower right of its centre, not the upper right.
  const double cx = a.fieldPixelX(f.grid.centreX(0)), cy = a.fieldPixelY(f.grid.centreY(0));
  const double o = 0.3 * len / std::sqrt(2.0);
  EXPECT_TRUE(
      isInk(img.pixel(static_cast<int>(std::lround(cx + o)), static_cast<int>(std::lround(cy + o))),
            100));
  EXPECT_FALSE(isInk(
      img.pixel(static_cast<int>(std::lround(cx + o)), static_cast<int>(std::lround(cy - o)))));
}

TEST(FigureArrows, SparselySampledCellsAreLeftOut) {
  analysis::VectorField f = vectorField(4, 1, -2 * kSigma, -0.5 * kSigma);
  const std::int64_t counts[4] = {400, 300, 19,
                                  5};  // median (of 4: the upper middle) 300 -> threshold 15
  for (int i = 0; i < 4; ++i) f.u[i] = 0.1, f.v[i] = 0, f.count[i] = counts[i];
  const Axes a = plainAxes(800, 300, -2, 2, -0.5, 0.5);
  Canvas img(Image(800, 300));
  clearFigure(img);
  const ArrowFieldResult res = drawArrowField(img, a, f);
  EXPECT_EQ(res.min_count, 15);
  EXPECT_EQ(res.arrows, 3);
  ArrowStyle all;
  all.min_count_fraction = 0;
  EXPECT_EQ(arrowFieldScale(a, f, all).min_count, 1);
}

TEST(FigureArrows, MagnitudeScaleLegendAndClipping) {
  analysis::VectorField f = vectorField(5, 5, -2.5 * kSigma, -2.5 * kSigma);
  for (std::size_t k = 0; k < f.grid.size(); ++k)
    f.u[k] = 0.04 * (1 + k % 3), f.v[k] = 0, f.count[k] = 5;
  f.u[4 + 5 * 2] = 3.0;  // one huge arrow at the right edge: must be clipped to the plot
  AxesLayoutOptions o;
  o.legend = true;
  o.colour_bar = true;
  o.colour_min = 0, o.colour_max = 3;
  const Axes a = plainAxes(800, 700, -2.5, 2.5, -2.5, 2.5, o);
  Canvas img(Image(800, 700));
  clearFigure(img);
  ArrowStyle st;
  const ArrowFieldResult res = drawArrowField(img, a, f, st);
  maybeWrite("figure_arrows_legend.png", img);
  // Scale: 95th percentile of the magnitudes (0.12) gets 0.9 cells.
  EXPECT_NEAR(res.pixels_per_value, 0.9 * a.scale / 0.12, 1e-9);
  EXPECT_DOUBLE_EQ(res.legend_value, 0.1);  // nearest of 0.1, 0.2, 0.25, 0.5 to 0.12
  EXPECT_FALSE(res.legend.empty());
  EXPECT_GT(res.legend.y, a.plot.bottom());
  EXPECT_LE(res.legend.right(), 800);
  EXPECT_FALSE(res.colour_bar.empty());
  // Nothing of the arrows outside the plot, except the colour bar and legend.
  for (int y = a.plot.y; y < a.plot.bottom(); ++y)
    for (int x = a.plot.right(); x < a.colour_bar.x - 2; ++x)
      ASSERT_EQ(img.pixel(x, y), kWhite) << x << "," << y;
}

// clip_radius: arrows of cells at and beyond the rim stay inside it, slid
// back along their line (the long outward ones, one whose cell centre lies
// outside), and one whose line misses the disc is left out.
TEST(FigureArrows, ArrowsStayInsideTheClipDisc) {
  analysis::VectorField f = vectorField(27, 27, -13.5 * kSigma, -13.5 * kSigma);
  auto set = [&](int x, int y, double u, double v) {
    const std::size_t k = static_cast<std::size_t>(x + 13) + 27 * static_cast<std::size_t>(y + 13);
    f.u[k] = u, f.v[k] = v, f.count[k] = 100;
  };
  int interior = 0;
  for (int y = -5; y <= 5; ++y)
    for (int x = -5; x <= 5; ++x) set(x, y, 0.1, 0), ++interior;  // the scale: 0.1 gets 0.9 cells
  set(12, 0, 0.3, 0);                                             // outward, 2.7 cells long
  set(0, -12, 0, -0.3);                                           // outward, 2.7 cells long
  set(-13, 0, 0.1, 0);  // centre outside the rim, pointing in
  set(0, 13, 0.1, 0);   // its line y = 13 misses the disc
  const Axes a = plainAxes(900, 900, -14, 14, -14, 14);
  Canvas img(Image(900, 900));
  clearFigure(img);
  ArrowStyle st;
  st.clip_radius = 12.5;
  const ArrowFieldResult res = drawArrowField(img, a, f, st);
  maybeWrite("figure_arrows_clip_disc.png", img);
  EXPECT_EQ(res.arrows, interior + 3);
  const double rim_px = 12.5 * a.scale;
  for (int y = a.plot.y; y < a.plot.bottom(); ++y)
    for (int x = a.plot.x; x < a.plot.right(); ++x) {
      if (std::hypot(x - a.pixelX(0), y - a.pixelY(0)) > rim_px) {
        ASSERT_EQ(img.pixel(x, y), kWhite) << x << "," << y;
      }
    }
  auto inkAt = [&](double x, double y) {
    return isInk(img.pixel(static_cast<int>(std::lround(a.pixelX(x))),
                           static_cast<int>(std::lround(a.pixelY(y)))));
  };
  EXPECT_TRUE(inkAt(11.5, 0));
  EXPECT_TRUE(inkAt(0, -11.5));
  EXPECT_TRUE(inkAt(-11.9, 0));
}

// ---------------------------------------------------------------- scalars

TEST(FigureScalar, CellColourIsTheColourMapOfItsValue) {
  analysis::ScalarField f;
  f.grid = {7, 5, -3.5 * kSigma, -2.5 * kSigma, kSigma, kSigma};
  f.value.resize(f.grid.size());
  f.count.assign(f.grid.size(), 3);
  for (std::size_t k = 0; k < f.value.size(); ++k) f.value[k] = 10.0 + 7.3 * k;
  f.value[3 + 7 * 2] = std::nan("");
  f.count[0] = 0;
  const Axes a = plainAxes(700, 600, -3.5, 3.5, -2.5, 2.5);
  for (const std::string map : {"viridis", "magma", "diverging"}) {
    Canvas img(Image(700, 600));
    clearFigure(img);
    ScalarMapOptions opt;
    opt.min_count = 1;
    drawScalarMap(img, a, f, map, 10, 200, opt);
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 7; ++i) {
        const std::size_t k = i + 7 * j;
        const int x = static_cast<int>(std::lround(a.fieldPixelX(f.grid.centreX(i))));
        const int y = static_cast<int>(std::lround(a.fieldPixelY(f.grid.centreY(j))));
        if (k == 0 || !std::isfinite(f.value[k])) {
          EXPECT_EQ(img.pixel(x, y), kWhite) << map << " cell " << k;
          continue;
        }
        const Rgba want = analysis::colourMap(map, (f.value[k] - 10) / 190.0);
        EXPECT_EQ(img.pixel(x, y), want) << map << " cell " << k;
        // The whole cell, edges included (cells tile the plot seamlessly; the
        // plot's edge clips the outer cells).
        const int x0 =
            std::max(a.plot.x, static_cast<int>(std::ceil(a.fieldPixelX(f.grid.x0 + i * kSigma))));
        const int y0 = std::max(
            a.plot.y, static_cast<int>(std::ceil(a.fieldPixelY(f.grid.y0 + (j + 1) * kSigma))));
        EXPECT_EQ(img.pixel(x0, y0), want) << map << " corner of cell " << k;
      }
    if (map == "viridis") maybeWrite("figure_scalar_cells.png", img);
  }
  Canvas img(Image(700, 600));
  EXPECT_THROW(drawScalarMap(img, a, f, "jet", 0, 1), InputError);
  EXPECT_THROW(drawScalarMap(img, a, f, "viridis", 1, 1), Error);
}

TEST(FigureScalar, ContourOfRadialFieldFollowsTheCircle) {
  analysis::ScalarField f;
  f.grid = analysis::FieldGrid::centred(10 * kSigma, 0.5 * kSigma);
  f.value.resize(f.grid.size());
  f.count.assign(f.grid.size(), 1);
  for (int j = 0; j < f.grid.ny; ++j)
    for (int i = 0; i < f.grid.nx; ++i)
      f.value[i + f.grid.nx * j] =
          std::hypot(f.grid.centreX(i), f.grid.centreY(j)) / kSigma;  // r / sigma
  const Axes a = plainAxes(800, 800, -10, 10, -10, 10);
  Canvas img(Image(800, 800));
  clearFigure(img);
  ContourStyle st;
  st.labels = false;
  st.colour = {200, 0, 0, 255};
  const ContourResult res = drawContours(img, a, f, {3.0, 6.5}, st);
  EXPECT_GT(res.segments, 40);
  for (double radius : {3.0, 6.5})
    for (int k = 0; k < 72; ++k) {
      const double t = kTwoPiTest * k / 72;
      const double px = a.pixelX(radius * std::cos(t)), py = a.pixelY(radius * std::sin(t));
      // The nearest pixel to the analytic circle is line-coloured.
      int best = 255;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          best = std::min(best, colourDistance(img.pixel(static_cast<int>(std::lround(px)) + dx,
                                                         static_cast<int>(std::lround(py)) + dy),
                                               st.colour));
      EXPECT_LE(best, 60) << "r " << radius << " angle " << k * 5;
    }
  // Off the circles: background.
  EXPECT_EQ(img.pixel(static_cast<int>(a.pixelX(0)), static_cast<int>(a.pixelY(0))), kWhite);
  EXPECT_EQ(img.pixel(static_cast<int>(a.pixelX(4.7)), static_cast<int>(a.pixelY(0))), kWhite);
  EXPECT_EQ(img.pixel(static_cast<int>(a.pixelX(0)), static_cast<int>(a.pixelY(8.5))), kWhite);
  maybeWrite("figure_contour_circle.png", img);
}

TEST(FigureScalar, EveryContourLevelGetsOneLabel) {
  const analysis::ScalarField f = pressureField(degToRad(40));
  AxesLayoutOptions o;
  const Axes a = plainAxes(900, 900, -13, 13, -13, 13, o);
  Canvas img(Image(900, 900));
  clearFigure(img);
  const std::vector<double> levels = {100, 150};
  ContourStyle st;
  const ContourResult res = drawContours(img, a, f, levels, st);
  ASSERT_EQ(res.labelled.size(), 2u);
  for (std::size_t i = 0; i < res.label_boxes.size(); ++i) {
    const Rect& b = res.label_boxes[i];
    EXPECT_TRUE(b.x >= a.plot.x && b.right() <= a.plot.right() && b.y >= a.plot.y &&
                b.bottom() <= a.plot.bottom());
    // The halo makes white pixels around dark text inside the box.
    int dark = 0;
    for (int y = b.y; y < b.bottom(); ++y)
      for (int x = b.x; x < b.right(); ++x)
        dark += colourDistance(img.pixel(x, y), st.label_text) < 60;
    EXPECT_GT(dark, 5) << "label " << res.labelled[i];
  }
  EXPECT_FALSE(res.label_boxes[0].x < res.label_boxes[1].right() &&
               res.label_boxes[1].x < res.label_boxes[0].right() &&
               res.label_boxes[0].y < res.label_boxes[1].bottom() &&
               res.label_boxes[1].y < res.label_boxes[0].bottom());
}

// ---------------------------------------------------------------- markers

TEST(FigureMarkers, ContactZoneAnglesFollowM1) {
  // z = -r tan(gamma) cos(omega t - alpha - theta): at co-rotating azimuth
  // theta' = theta - omega t, dz/dt ~ sin(-alpha - theta').
  for (double alpha_deg : {0.0, 30.0, 144.0, 250.0}) {
    const double alpha = degToRad(alpha_deg);
    const ContactZoneAngles c = contactZoneAngles(alpha);
    EXPECT_NEAR(std::cos(c.normal_azimuth), std::cos(-alpha), 1e-12);
    EXPECT_NEAR(std::sin(c.normal_azimuth), std::sin(-alpha), 1e-12);
    double sweep = std::fmod(c.rising_to - c.rising_from, 2 * kPi);
    if (sweep < 0) sweep += 2 * kPi;
    EXPECT_NEAR(sweep, kPi, 1e-12);
    for (double f : {0.05, 0.5, 0.95}) {
      const double inside = c.rising_from + f * kPi, outside = inside + kPi;
      EXPECT_GT(std::sin(-alpha - inside), 0) << alpha_deg;
      EXPECT_LT(std::sin(-alpha - outside), 0) << alpha_deg;
    }
  }
}

TEST(FigureMarkers, RimNormalsAndRisingHalf) {
  const Axes a = plainAxes(800, 800, -14, 14, -14, 14);
  Canvas img(Image(800, 800));
  clearFigure(img);
  ContactZoneMarkers m;
  m.pan_radius = 12.5;
  m.rising_from = 0, m.rising_to = kPi;  // upper half
  drawRisingHalf(img, a, m);
  drawContactZoneMarkers(img, a, m);
  maybeWrite("figure_markers.png", img);
  // Rim pixels.
  for (int k = 0; k < 36; ++k) {
    const double t = kTwoPiTest * k / 36 + 0.05;
    const int x = static_cast<int>(std::lround(a.pixelX(12.5 * std::cos(t))));
    const int y = static_cast<int>(std::lround(a.pixelY(12.5 * std::sin(t))));
    EXPECT_LT(colourDistance(img.pixel(x, y), m.rim_colour), 100) << "rim at " << k * 10;
  }
  // Shaded above, not below.
  const Rgba up = img.pixel(static_cast<int>(a.pixelX(-6)), static_cast<int>(a.pixelY(6)));
  const Rgba down = img.pixel(static_cast<int>(a.pixelX(-6)), static_cast<int>(a.pixelY(-6)));
  EXPECT_NE(up, kWhite);
  EXPECT_GT(up.b, up.r);
  EXPECT_EQ(down, kWhite);
  // The n arrow along +x, -n along -x: ink on the axis at +-0.3 R.
  EXPECT_TRUE(isInk(img.pixel(static_cast<int>(std::lround(a.pixelX(3.7))),
                              static_cast<int>(std::lround(a.pixelY(0)))),
                    100));
  EXPECT_TRUE(isInk(img.pixel(static_cast<int>(std::lround(a.pixelX(-3.7))),
                              static_cast<int>(std::lround(a.pixelY(0)))),
                    100));
  EXPECT_FALSE(isInk(img.pixel(static_cast<int>(std::lround(a.pixelX(0))),
                               static_cast<int>(std::lround(a.pixelY(-3.7))))));
}

TEST(FigureMarkers, AzimuthMarkerSitsOutsideTheRimAtItsAngle) {
  const Axes a = plainAxes(800, 800, -15, 15, -15, 15);
  for (double deg : {40.0, 130.0, -100.0}) {
    Canvas img(Image(800, 800));
    clearFigure(img);
    const Rgba red{200, 30, 30, 255};
    const double az = degToRad(deg);
    drawAzimuthMarker(img, a, az, 12.5, 8.0, "max", red);
    // Triangle: a little way outside the rim along the azimuth.
    const double r = 12.5 * a.scale + 4 + 9;
    const int x = static_cast<int>(std::lround(a.pixelX(0) + r * std::cos(az)));
    const int y = static_cast<int>(std::lround(a.pixelY(0) - r * std::sin(az)));
    EXPECT_LE(colourDistance(img.pixel(x, y), red), 10) << deg;
    // Ring around (8, az): on the ring, not at its centre.
    const double rr = std::max(7.0, 0.55 * a.scale);
    const double px = a.pixelX(8 * std::cos(az)), py = a.pixelY(8 * std::sin(az));
    EXPECT_EQ(img.pixel(static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py))),
              kWhite)
        << deg;
    EXPECT_LE(colourDistance(img.pixel(static_cast<int>(std::lround(px + rr)),
                                       static_cast<int>(std::lround(py))),
                             red),
              60)
        << deg;
    // Nothing on the opposite side.
    const int ox = static_cast<int>(std::lround(a.pixelX(0) - r * std::cos(az)));
    const int oy = static_cast<int>(std::lround(a.pixelY(0) + r * std::sin(az)));
    EXPECT_EQ(img.pixel(ox, oy), kWhite) << deg;
  }
}

// ---------------------------------------------------------------- whole figures

TEST(FigureWhole, VelocityFigures) {
  FigureInfo info;
  info.title = "f = 25.5 Hz, \u03b1 = 144\u00b0 \u2014 bottom-layer velocity";
  info.subtitle = "mean over 400 snapshots 1 ms apart, lab frame";
  const analysis::VectorField bottom = bottomField();
  const Image plan = velocityFigure(bottom, info).image();
  EXPECT_EQ(plan.width, 1200);
  EXPECT_GT(plan.height, 900);
  EXPECT_LT(plan.height, 1300);
  maybeWrite("figure_velocity_bottom.png", plan);

  FigureInfo slab = info;
  slab.title = "f = 25.5 Hz, \u03b1 = 144\u00b0 \u2014 vertical cross-section";
  slab.subtitle = "slab one \u03c3 thick through the pan centre; arrows show direction only";
  slab.arrows.length = ArrowLength::Fixed;
  const Image cross = velocityFigure(slabField(), slab).image();
  EXPECT_LT(cross.height, plan.height);
  maybeWrite("figure_velocity_slab.png", cross);

  FigureInfo fixed_h = info;
  fixed_h.height = 1000;
  EXPECT_EQ(velocityFigure(bottom, fixed_h).height(), 1000);
  FigureInfo bad = info;
  bad.sigma = 0;
  EXPECT_THROW(velocityFigure(bottom, bad), Error);
}

// The vertical section: the pan's bottom and side wall lines where M1 puts
// them, and a z axis ending one sigma above the highest row of arrows
// (slabField's bed reaches the row 3 to 4 sigma; its grid runs to 9 sigma),
// or just above a lower lid, with the lid line drawn there.
TEST(FigureWhole, VelocitySectionShowsThePanAndEndsAboveTheBed) {
  const analysis::VectorField slab = slabField();
  FigureInfo info;
  info.arrows.length = ArrowLength::Fixed;
  const Rgba outline{110, 110, 110, 255};
  auto at = [](const Image& image, const Axes& a, double s, double z) {
    return image.at(static_cast<int>(std::lround(a.pixelX(s))),
                    static_cast<int>(std::lround(a.pixelY(z))));
  };

  const Axes open = velocityFigureAxes(slab, info);
  const Image image = velocityFigure(slab, info).image();
  maybeWrite("figure_velocity_section_outline.png", image);
  EXPECT_DOUBLE_EQ(open.y_max, 5.0);
  EXPECT_LE(open.x_min, -13.0);  // the wall lines inside the frame
  EXPECT_GE(open.x_max, 13.0);
  // Between the arrows: the bottom at z = 0, the walls at s = -R and +R up
  // to the top of the plot.
  EXPECT_LT(colourDistance(at(image, open, -6.5, 0), outline), 40);
  EXPECT_LT(colourDistance(at(image, open, 6.5, 0), outline), 40);
  for (double z : {1.0, 4.75})
    for (double s : {-12.5, 12.5})
      EXPECT_LT(colourDistance(at(image, open, s, z), outline), 40) << s << ", " << z;
  EXPECT_EQ(at(image, open, -6.5, 4.75), kWhite);

  FigureInfo lidded = info;
  lidded.lid_height = 3 * kSigma;
  const Axes low = velocityFigureAxes(slab, lidded);
  const Image under_lid = velocityFigure(slab, lidded).image();
  EXPECT_NEAR(low.y_max, 3.3, 1e-9);
  EXPECT_LT(colourDistance(at(under_lid, low, -6.5, 3), outline), 40);
  EXPECT_LT(colourDistance(at(under_lid, low, 12.5, 2), outline), 40);
  EXPECT_EQ(at(under_lid, low, 12.5, 3.15), kWhite);  // the wall ends at the lid

  FigureInfo bare = info;
  bare.draw_rim = false;
  const Image no_outline = velocityFigure(slab, bare).image();
  const Axes bare_axes = velocityFigureAxes(slab, bare);
  EXPECT_DOUBLE_EQ(bare_axes.y_max, 9.0);
  EXPECT_EQ(at(no_outline, bare_axes, -6.5, 0), kWhite);
}

TEST(FigureWhole, PressureFigure) {
  const double peak_az = degToRad(40);
  const analysis::ScalarField f = pressureField(peak_az);
  analysis::PressurePeak peak;
  // The cell of the largest value.
  std::size_t best = 0;
  for (std::size_t k = 0; k < f.value.size(); ++k)
    if (f.value[k] > f.value[best]) best = k;
  const double bx = f.grid.centreX(static_cast<int>(best % f.grid.nx));
  const double by = f.grid.centreY(static_cast<int>(best / f.grid.nx));
  peak.azimuth = std::atan2(by, bx), peak.radius = std::hypot(bx, by), peak.value = f.value[best];
  peak.block_maxima.mean = degToRad(42), peak.block_maxima.spread = degToRad(17);
  peak.block_maxima.resultant = 0.95, peak.block_maxima.samples = 300;
  const std::string text = pressurePeakText(peak, kSigma);
  EXPECT_NE(text.find("42\u00b0 \u00b1 17\u00b0"), std::string::npos) << text;
  EXPECT_NE(text.find("n = 300"), std::string::npos) << text;

  FigureInfo info;
  info.title = "f = 25.5 Hz, \u03b1 = 144\u00b0 \u2014 contact-zone pressure";
  const ContactZoneAngles c = contactZoneAngles(degToRad(144));
  info.normal_azimuth = c.normal_azimuth;
  info.rising_from = c.rising_from, info.rising_to = c.rising_to;
  const Image lines = pressureFigure(f, peak, info).image();  // default: the paper's contour lines
  maybeWrite("figure_pressure_lines.png", lines);
  info.pressure_fill = true;
  const Image filled = pressureFigure(f, peak, info).image();
  maybeWrite("figure_pressure_filled.png", filled);
  EXPECT_EQ(filled.width, 1200);
  EXPECT_EQ(lines.height, filled.height);
  // The axes name the frame turning with the pan (x', y'): glyphs the font has.
  for (char32_t c : {U'\u2032', U'\u03c9'}) EXPECT_TRUE(figureFont().hasGlyph(c));
}

// The longest titles and subtitles panflow figure writes (figure_cmd.cpp),
// with the widest numbers: every text whole (wrapped, never cut: there is no
// ellipsis any more) and inside the figure.
// The rotation arrow outside the rim of the bottom-layer figure: its ink
// lies on the arc between 25 and 65 degrees, and its head (where the ink is
// widest across the arc) is at the end the sense names: 65 degrees for
// counter-clockwise (model.md M1), 25 degrees for clockwise. No arrow: no
// such ink.
TEST(FigureMarkers, RotationArrowShowsTheSense) {
  const Rgba ink{170, 40, 30, 255};
  auto inkNear = [&](const Image& image, const Axes& axes, double radius, double deg) {
    const double x = axes.pixelX(radius * std::cos(degToRad(deg)));
    const double y = axes.pixelY(radius * std::sin(degToRad(deg)));
    long n = 0;
    for (int j = int(y) - 12; j <= int(y) + 12; ++j)
      for (int i = int(x) - 12; i <= int(x) + 12; ++i)
        if (std::hypot(i - x, j - y) <= 11 && image.contains(i, j) &&
            colourDistance(image.at(i, j), ink) < 40)
          ++n;
    return n;
  };
  FigureInfo info;
  info.title = "rotation";
  const analysis::VectorField field = bottomField();
  // The axes the figure uses: the same layout as velocityFigure's with the
  // room the arrow asks for (R + 2.2 sigma each way).
  const double reach = kR / kSigma + 2.2;
  AxesLayoutOptions o;
  o.title = info.title;
  o.colour_bar = true;
  o.colour_label = info.arrows.colour_label;
  o.legend = true;
  const double radius = kR / kSigma + 1.2;
  long total[2] = {0, 0};
  for (int sense : {1, -1}) {
    info.rotation_sense = sense;
    const Image image = velocityFigure(field, info).image();
    maybeWrite(sense > 0 ? "figure_rotation_ccw.png" : "figure_rotation_cw.png", image);
    {
      Axes probe;
      probe.unit = kSigma;
      const ArrowFieldResult s = arrowFieldScale(probe, field, info.arrows);
      o.colour_min = s.colour_min, o.colour_max = s.colour_max;
    }
    const Axes axes =
        Axes::layout({0, 0, image.width, image.height}, -reach, reach, -reach, reach, kSigma, o);
    const long at25 = inkNear(image, axes, radius, 27), at65 = inkNear(image, axes, radius, 63);
    const long middle = inkNear(image, axes, radius, 45);
    EXPECT_GT(middle, 10) << "sense " << sense << ": no arc at 45 degrees";
    if (sense > 0)
      EXPECT_GT(at65, 2 * at25) << "counter-clockwise: the head belongs at 65 degrees";
    else
      EXPECT_GT(at25, 2 * at65) << "clockwise: the head belongs at 25 degrees";
    // Nothing of it on the other side of the pan.
    EXPECT_EQ(inkNear(image, axes, radius, 225), 0);
    total[sense > 0] = at25 + at65 + middle;
  }
  EXPECT_GT(total[0], 0);
  EXPECT_GT(total[1], 0);
  info.rotation_sense = 0;
  const Image none = velocityFigure(field, info).image();
  long red = 0;
  for (int y = 0; y < none.height; ++y)
    for (int x = 0; x < none.width; ++x) red += colourDistance(none.at(x, y), ink) < 40;
  EXPECT_EQ(red, 0);
}

TEST(FigureLayout, LongestRealLabelsFitWithoutCutting) {
  const std::string state = "f = 123.45 Hz, \u03b1 = 337.5\u00b0";
  const long before = textOverflows();
  FigureInfo info;
  info.title = state + " \u2014 velocity of the bottom layer";
  info.subtitle =
      "mean lab velocity over 400 snapshots, seen from above (from snapshots_of_a_long_run.pfs)";
  info.rotation_sense = 1;  // as figure_cmd.cpp draws it
  Canvas bottom = velocityFigure(bottomField(), info);
  info.rotation_sense = 0;
  info.title = state + " \u2014 velocity in the vertical section";
  info.subtitle =
      "slab one \u03c3 thick through the pan centre, along the pan normal's azimuth, 400 "
      "snapshots; arrows show direction only (from snapshots_of_a_long_run.pfs)";
  info.arrows.length = ArrowLength::Fixed;
  Canvas section = velocityFigure(slabField(), info);
  info.title = state + " \u2014 contact-zone pressure (co-rotating with \u03c9t)";
  analysis::PressurePeak peak;
  peak.azimuth = degToRad(-172.5), peak.radius = 11.25 * kSigma, peak.value = 12345;
  peak.block_maxima.mean = degToRad(-172.5), peak.block_maxima.spread = degToRad(103);
  peak.block_maxima.resultant = 0.95, peak.block_maxima.samples = 29999;
  info.subtitle = "1234.5 revolutions, 123456789 bottom hits";  // the figure adds the peak
  info.pressure_fill = true;
  Canvas pressure = pressureFigure(pressureField(degToRad(40)), peak, info);
  EXPECT_EQ(textOverflows(), before) << "a text reached outside its figure";
  for (const Canvas* c : {&bottom, &section, &pressure}) EXPECT_EQ(c->width(), 1200);
  // The long subtitle needed more than one line: the plot moved down.
  FigureInfo plain;
  plain.title = "short";
  EXPECT_GT(velocityFigure(bottomField(), info).height(),
            velocityFigure(bottomField(), plain).height());
}

TEST(FigureFormats, SvgAndPdfMatchThePng) {
  FigureInfo info;
  info.title = "f = 25.5 Hz, α = 144° — bottom-layer velocity";
  info.subtitle = "mean over 400 snapshots 1 ms apart, lab frame";
  info.rotation_sense = 1;
  testing::expectVectorFormatsMatchPng(velocityFigure(bottomField(), info), "velocity_bottom");
  info.rotation_sense = 0;
  info.arrows.length = ArrowLength::Fixed;
  testing::expectVectorFormatsMatchPng(velocityFigure(slabField(), info), "velocity_section");
  const analysis::ScalarField f = pressureField(degToRad(40));
  analysis::PressurePeak peak;
  peak.azimuth = degToRad(40), peak.radius = 8.5 * kSigma, peak.value = 200;
  const ContactZoneAngles c = contactZoneAngles(degToRad(144));
  info.normal_azimuth = c.normal_azimuth;
  info.rising_from = c.rising_from, info.rising_to = c.rising_to;
  info.pressure_fill = true;
  testing::expectVectorFormatsMatchPng(pressureFigure(f, peak, info), "pressure");
}

}  // namespace
}  // namespace panflow::figures
