// Colour maps, per-particle colours, FreeType text and 2D overlays (all CPU).
#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/overlay2d.hpp"
#include "panflow/render/text.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::render {
namespace {

Rgba hex(unsigned v) { return {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v), 255}; }

void expectNear(Rgba got, Rgba want, int tol, const std::string& what) {
  EXPECT_LE(std::abs(got.r - want.r), tol) << what << " r " << int(got.r) << " vs " << int(want.r);
  EXPECT_LE(std::abs(got.g - want.g), tol) << what << " g " << int(got.g) << " vs " << int(want.g);
  EXPECT_LE(std::abs(got.b - want.b), tol) << what << " b " << int(got.b) << " vs " << int(want.b);
  EXPECT_EQ(got.a, 255) << what;
}

// ---------------------------------------------------------------- colour maps

TEST(ColourMap, ViridisPublishedValues) {
  expectNear(colourMap("viridis", 0.0), hex(0x440154), 1, "viridis(0)");
  expectNear(colourMap("viridis", 0.5), hex(0x21918c), 1, "viridis(0.5)");
  expectNear(colourMap("viridis", 1.0), hex(0xfde725), 1, "viridis(1)");
  // Further published points (matplotlib's viridis(0.25) and (0.75)).
  expectNear(colourMap("viridis", 0.25), hex(0x3b528b), 1, "viridis(0.25)");
  expectNear(colourMap("viridis", 0.75), hex(0x5ec962), 1, "viridis(0.75)");
}

TEST(ColourMap, ClampsOutOfRangeAndNaN) {
  EXPECT_EQ(colourMap("viridis", -3.0), colourMap("viridis", 0.0));
  EXPECT_EQ(colourMap("viridis", 7.0), colourMap("viridis", 1.0));
  EXPECT_EQ(colourMap("viridis", std::nan("")), colourMap("viridis", 0.0));
  EXPECT_EQ(colourMap("diverging", 1.5), colourMap("diverging", 1.0));
}

TEST(ColourMap, ViridisLuminanceIncreasesMonotonically) {
  // viridis is built to have monotonically increasing lightness; a mistyped
  // table entry would almost certainly break this.
  double previous = -1;
  for (int i = 0; i < 256; ++i) {
    const Rgba c = colourMap("viridis", (i + 0.5) / 256.0);
    const double y = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
    EXPECT_GE(y, previous - 0.75) << "entry " << i;
    previous = y;
  }
}

TEST(ColourMap, DivergingIsMorelandCoolWarm) {
  // Moreland (2009), CoolWarmFloat33: ends and middle.
  expectNear(colourMap("diverging", 0.0), Rgba{59, 76, 192, 255}, 1, "cool end");
  expectNear(colourMap("diverging", 0.5), Rgba{221, 221, 221, 255}, 1, "middle");
  expectNear(colourMap("diverging", 1.0), Rgba{180, 4, 38, 255}, 1, "warm end");
  EXPECT_EQ(colourMap("coolwarm", 0.3), colourMap("diverging", 0.3));
  // Blue below the middle, red above.
  const Rgba lo = colourMap("diverging", 0.25), hi = colourMap("diverging", 0.75);
  EXPECT_GT(lo.b, lo.r + 40);
  EXPECT_GT(hi.r, hi.b + 40);
}

TEST(ColourMap, MagmaEnds) {
  expectNear(colourMap("magma", 0.0), hex(0x000004), 1, "magma(0)");
  expectNear(colourMap("magma", 1.0), hex(0xfcfdbf), 1, "magma(1)");
}

TEST(ColourMap, UnknownNameListsValidNames) {
  try {
    colourMap("jet", 0.5);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("jet"), std::string::npos) << m;
    EXPECT_NE(m.find("viridis"), std::string::npos) << m;
    EXPECT_NE(m.find("diverging"), std::string::npos) << m;
    EXPECT_NE(m.find("magma"), std::string::npos) << m;
  }
  EXPECT_TRUE(isColourMap("viridis"));
  EXPECT_FALSE(isColourMap("Viridis"));
}

// ---------------------------------------------------------- particle colours

// Particles on rings of radius 0.02 .. 0.12 m at various angles, in the plane
// z = 0.01 m, velocities from `velocity(r)`.
template <class F>
sim::Frame ringFrame(F velocity, double time = 0) {
  sim::Frame f;
  f.time = time;
  for (int ring = 0; ring < 6; ++ring) {
    const double rad = 0.02 + 0.02 * ring;
    for (int k = 0; k < 12; ++k) {
      const double phi = 2 * kPi * (k + 0.3 * ring) / 12;
      const Vec3 r(rad * std::cos(phi), rad * std::sin(phi), 0.01);
      f.position.push_back(r);
      f.velocity.push_back(velocity(r));
      f.spin.push_back(Vec3(0, 0, 10 * rad));
    }
  }
  return f;
}

RenderConfig configFor(ColourMode mode) {
  RenderConfig c;
  c.colour = mode;
  return c;
}

const sim::PanKinematics& kinematics() {
  static const sim::PanKinematics k{sim::PanParams{}};
  return k;
}

// Index of the viridis entry nearest to c.
int viridisIndex(Rgba c) {
  int best = -1, best_d = INT_MAX;
  for (int i = 0; i < 256; ++i) {
    const Rgba m = colourMap("viridis", (i + 0.5) / 256);
    const int d = (m.r - c.r) * (m.r - c.r) + (m.g - c.g) * (m.g - c.g) + (m.b - c.b) * (m.b - c.b);
    if (d < best_d) best_d = d, best = i;
  }
  return best;
}

TEST(ParticleColours, TangentialCounterClockwiseIsRed) {
  const double omega = 5;  // rad/s about +z: counter-clockwise seen from above
  const auto frame = ringFrame([&](const Vec3& r) { return Vec3(-omega * r.y(), omega * r.x(), 0); });
  ParticleColours pc(configFor(ColourMode::Tangential), kinematics());
  EXPECT_EQ(pc.mapName(), "diverging");
  EXPECT_EQ(pc.label(), "tangential velocity [m/s]");
  const auto colours = pc.colours(frame);
  ASSERT_EQ(colours.size(), frame.position.size());
  for (std::size_t i = 0; i < colours.size(); ++i)
    EXPECT_GT(colours[i].r, colours[i].b + 10) << "particle " << i;
  EXPECT_TRUE(pc.hasFixedRange());
  EXPECT_DOUBLE_EQ(pc.rangeMin(), -pc.rangeMax());  // symmetric
  EXPECT_GT(pc.rangeMax(), 0);

  // Clockwise: the blue end.
  const auto cw = ringFrame([&](const Vec3& r) { return Vec3(omega * r.y(), -omega * r.x(), 0); });
  ParticleColours pc2(configFor(ColourMode::Tangential), kinematics());
  for (const Rgba& c : pc2.colours(cw)) EXPECT_GT(c.b, c.r + 10);
}

TEST(ParticleColours, RadialOutwardIsRed) {
  // Outward flow with some rotation on top: only the radial part counts.
  const auto frame = ringFrame([](const Vec3& r) {
    const Vec3 rhat = Vec3(r.x(), r.y(), 0).normalized();
    return Vec3(0.1 * rhat + 0.3 * Vec3(-rhat.y(), rhat.x(), 0) + Vec3(0, 0, -0.05));
  });
  ParticleColours pc(configFor(ColourMode::Radial), kinematics());
  const auto values = pc.values(frame);
  for (double v : values) EXPECT_NEAR(v, 0.1, 1e-12);
  for (const Rgba& c : pc.colours(frame)) EXPECT_GT(c.r, c.b + 10);
  EXPECT_EQ(pc.label(), "radial velocity [m/s]");
}

TEST(ParticleColours, HeightAboveTheTiltedBottom) {
  const auto& kin = kinematics();
  const double t = 0.0123;
  const sim::PanPose pose = kin.pose(t);
  sim::Frame f;
  f.time = t;
  // Heights 0.006 .. 0.04 m above the bottom plane, spread over the pan.
  for (int i = 0; i < 40; ++i) {
    const double h = 0.006 + 0.034 * i / 39.0;
    const Vec3 in_plane = pose.normal.cross(Vec3::UnitX()).normalized() * (0.003 * (i % 7) - 0.01);
    f.position.push_back(pose.centre + in_plane + h * pose.normal);
    f.velocity.push_back(Vec3::Zero());
    f.spin.push_back(Vec3::Zero());
  }
  ParticleColours pc(configFor(ColourMode::Height), kin);
  const auto v = pc.values(f);
  for (int i = 0; i < 40; ++i) EXPECT_NEAR(v[i], 0.006 + 0.034 * i / 39.0, 1e-12);
  const auto c = pc.colours(f);
  EXPECT_EQ(pc.mapName(), "viridis");
  // Particle 30 is higher than particle 5: nearer the top (yellow) of the map.
  EXPECT_GT(viridisIndex(c[30]), viridisIndex(c[5]) + 50);
  EXPECT_GE(viridisIndex(c[39]), 250);  // above the 98th percentile: clamped to the top
  EXPECT_LE(viridisIndex(c[0]), 5);
}

TEST(ParticleColours, AutoRangeIsRobustAndFixedAfterFirstFrame) {
  sim::Frame f;
  for (int i = 0; i < 100; ++i) {
    f.position.push_back(Vec3(0.01 * (i % 10), 0.01 * (i / 10), 0.01));
    f.velocity.push_back(Vec3(0.01 * (i + 1), 0, 0));  // speeds 0.01 .. 1
    f.spin.push_back(Vec3::Zero());
  }
  f.velocity[7] = Vec3(1e6, 0, 0);  // one wild outlier
  ParticleColours pc(configFor(ColourMode::Speed), kinematics());
  pc.colours(f);
  EXPECT_TRUE(pc.hasFixedRange());
  EXPECT_NEAR(pc.rangeMin(), 0.03, 0.011);
  EXPECT_LT(pc.rangeMax(), 1.1);  // the outlier does not stretch the range
  const double lo = pc.rangeMin(), hi = pc.rangeMax();
  for (auto& v : f.velocity) v *= 3;
  pc.colours(f);
  EXPECT_EQ(pc.rangeMin(), lo);
  EXPECT_EQ(pc.rangeMax(), hi);
}

TEST(ParticleColours, RestingFirstFrameDoesNotFixTheRange) {
  auto rest = ringFrame([](const Vec3&) { return Vec3::Zero(); });
  ParticleColours pc(configFor(ColourMode::Speed), kinematics());
  const auto c0 = pc.colours(rest);
  EXPECT_FALSE(pc.hasFixedRange());
  EXPECT_LT(pc.rangeMin(), pc.rangeMax());
  for (const Rgba& c : c0) EXPECT_EQ(c, colourMap("viridis", 0));
  auto moving = ringFrame([](const Vec3& r) { return Vec3(r.x(), 0, 0); });
  pc.colours(moving);
  EXPECT_TRUE(pc.hasFixedRange());
}

TEST(ParticleColours, ConfigRangeAndMapAreUsed) {
  RenderConfig cfg = configFor(ColourMode::Speed);
  cfg.colour_min = 0;
  cfg.colour_max = 2;
  cfg.colour_map = "magma";
  ParticleColours pc(cfg, kinematics());
  EXPECT_TRUE(pc.hasFixedRange());
  auto f = ringFrame([](const Vec3&) { return Vec3(0.6, 0.8, 0); });  // |v| = 1
  for (const Rgba& c : pc.colours(f)) EXPECT_EQ(c, colourMap("magma", 0.5));
  EXPECT_EQ(pc.rangeMin(), 0);
  EXPECT_EQ(pc.rangeMax(), 2);

  cfg.colour_map = "rainbow";
  EXPECT_THROW(ParticleColours(cfg, kinematics()), InputError);
}

TEST(ParticleColours, SpinAndUniform) {
  auto f = ringFrame([](const Vec3&) { return Vec3::Zero(); });
  ParticleColours spin(configFor(ColourMode::Spin), kinematics());
  EXPECT_EQ(spin.label(), "spin |\u03c9| [rad/s]");
  const auto v = spin.values(f);
  EXPECT_NEAR(v[0], 0.2, 1e-12);
  const auto cs = spin.colours(f);
  EXPECT_GT(viridisIndex(cs.back()), viridisIndex(cs.front()));

  ParticleColours uni(configFor(ColourMode::Uniform), kinematics());
  const auto cu = uni.colours(f);
  EXPECT_FALSE(uni.hasColourBar());
  for (const Rgba& c : cu) EXPECT_EQ(c, cu.front());
}

TEST(ParticleColours, TracerBandsAreRememberedFromTheFirstFrame) {
  for (ColourMode mode : {ColourMode::TracerRadius, ColourMode::TracerHeight}) {
    sim::Frame f;
    const sim::PanPose pose = kinematics().pose(0);
    for (int i = 0; i < 50; ++i) {
      // Radius and height both grow with i.
      const double s = i / 49.0;
      f.position.push_back(Vec3(0.01 + 0.12 * s, 0, 0) + (0.006 + 0.03 * s) * pose.normal);
      f.velocity.push_back(Vec3::Zero());
      f.spin.push_back(Vec3::Zero());
    }
    ParticleColours pc(configFor(mode), kinematics());
    EXPECT_FALSE(pc.hasColourBar());
    const auto first = pc.colours(f);
    std::set<std::tuple<int, int, int>> distinct;
    for (const Rgba& c : first) distinct.insert({c.r, c.g, c.b});
    EXPECT_EQ(distinct.size(), 5u);  // five bands, five colours
    EXPECT_NE(first.front(), first.back());
    // Neighbouring bands differ.
    for (int b = 0; b + 1 < pc.tracerBands(); ++b) EXPECT_NE(bandColour(b), bandColour(b + 1));

    // Reverse the positions: every particle keeps its colour.
    sim::Frame g = f;
    std::reverse(g.position.begin(), g.position.end());
    g.time = 0.3;
    const auto later = pc.colours(g);
    for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(later[i], first[i]) << "particle " << i;
    // A fresh colourer sees the new positions.
    ParticleColours fresh(configFor(mode), kinematics());
    EXPECT_EQ(fresh.colours(g).front(), first.back());
  }
}

// ----------------------------------------------------------------------- text

TEST(Utf8, Decodes) {
  EXPECT_EQ(decodeUtf8("a\u03b1\u20ac\U0001F600"), (std::u32string{0x61, 0x3B1, 0x20AC, 0x1F600}));
  EXPECT_EQ(decodeUtf8("\xff"), std::u32string{0xFFFD});
  EXPECT_EQ(decodeUtf8("x\xce"), (std::u32string{'x', 0xFFFD}));
  EXPECT_EQ(decodeUtf8("\xc0\xaf"), std::u32string{0xFFFD});       // overlong
  EXPECT_EQ(decodeUtf8("\xed\xa0\x80"), std::u32string{0xFFFD});   // surrogate
  EXPECT_EQ(decodeUtf8("\xce\xb1z"), (std::u32string{0x3B1, 'z'}));
}

const Font& font() {
  static const Font f;
  return f;
}

TEST(Font, MissingFileNamesPathAndPackage) {
  try {
    Font f("/nonexistent/dir/NoSuchFont.ttf");
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/nonexistent/dir/NoSuchFont.ttf"), std::string::npos) << m;
    EXPECT_NE(m.find("fonts-dejavu-core"), std::string::npos) << m;
  }
}

TEST(Font, TextStaysInsideItsBox) {
  const Rgba bg{40, 40, 40, 255};
  Image before(420, 80, bg);
  Image img = before;
  const std::string s = "t = 1.25 s  \u03b1 = 144\u00b0  \u03c9 \u03c3 \u00b1 Wg";
  const int px = 20, x = 12, base = 50;
  font().draw(img, x, base, s, px, Rgba{255, 255, 255, 255});
  const int w = font().width(s, px), asc = font().ascent(px), desc = font().descent(px);
  EXPECT_GT(w, 150);
  EXPECT_LT(w, 420 - x);
  int changed = 0, max_cov = 0;
  for (int yy = 0; yy < img.height; ++yy)
    for (int xx = 0; xx < img.width; ++xx) {
      if (img.at(xx, yy) == before.at(xx, yy)) continue;
      ++changed;
      max_cov = std::max(max_cov, int(img.at(xx, yy).r));
      EXPECT_GE(xx, x - 2) << "pixel left of the text box at " << xx << "," << yy;
      EXPECT_LE(xx, x + w + 1) << "pixel right of the text box at " << xx << "," << yy;
      EXPECT_GE(yy, base - asc) << "pixel above the text box at " << xx << "," << yy;
      EXPECT_LT(yy, base + desc) << "pixel below the text box at " << xx << "," << yy;
    }
  EXPECT_GT(changed, 300);
  EXPECT_EQ(max_cov, 255);  // stems reach full coverage: crisp, not washed out
  // bounds() is the ink box.
  const TextBounds b = font().bounds(s, px);
  EXPECT_GE(b.left, -2);
  EXPECT_LE(b.right, w + 2);
  EXPECT_GE(b.top, -asc);
  EXPECT_LE(b.bottom, desc);
}

TEST(Font, RendersGreekAndSymbols) {
  // Each must be a real glyph, not the .notdef box that a missing one draws.
  auto ink = [](const std::string& s) {
    Image img(40, 40, Rgba{0, 0, 0, 255});
    font().draw(img, 8, 30, s, 24, Rgba{255, 255, 255, 255});
    return img.pixels;
  };
  const auto notdef = ink("\uE000");  // private use: not in DejaVu Sans
  const Image blank(40, 40, Rgba{0, 0, 0, 255});
  for (const char* s : {"\u03b1", "\u03c9", "\u03c3", "\u00b0", "\u00b1", "\u03b3", "\u2212"}) {
    EXPECT_TRUE(font().hasGlyph(decodeUtf8(s)[0])) << s;
    const auto p = ink(s);
    EXPECT_NE(p, notdef) << s;
    EXPECT_NE(p, blank.pixels) << s;
  }
  EXPECT_FALSE(font().hasGlyph(0xE000));
}

TEST(Font, AlphaBlends) {
  Image img(60, 40, Rgba{0, 0, 200, 255});
  font().draw(img, 5, 30, "H", 30, Rgba{255, 0, 0, 128});
  int full = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgba c = img.at(x, y);
      if (c.r >= 127) {  // fully covered stem pixels: half red over blue
        EXPECT_NEAR(c.b, 100, 2);
        ++full;
      }
      EXPECT_LE(c.r, 129);
    }
  EXPECT_GT(full, 20);
}

TEST(Font, TextAtTheEdgesIsClipped) {
  Image img(50, 30, Rgba{0, 0, 0, 255});
  const std::size_t size = img.pixels.size();
  const Rgba white{255, 255, 255, 255};
  font().draw(img, -15, 10, "Wxyz \u03c9\u00b1", 24, white);   // off the left and top
  font().draw(img, 30, 35, "Wxyz \u03c9\u00b1", 24, white);    // off the right and bottom
  font().draw(img, INT_MAX - 3, 10, "W", 24, white);           // far outside
  font().draw(img, INT_MIN + 3, INT_MIN + 3, "W", 24, white);
  font().draw(img, 10, INT_MAX, "W", 24, white);
  font().draw(img, 0, 20, "W", 0, white);  // no size: nothing
  font().draw(img, 0, 20, "W", 300, white);  // glyph larger than the image
  EXPECT_EQ(img.pixels.size(), size);
  EXPECT_EQ(img.width, 50);
  Image empty;
  font().draw(empty, 0, 0, "W", 12, white);  // zero-sized image
  EXPECT_TRUE(empty.pixels.empty());
}

// --------------------------------------------------------------- 2D overlays

TEST(Overlay, NiceTicks) {
  EXPECT_EQ(niceTicks(0, 1.13, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0}));
  const auto sym = niceTicks(-0.37, 0.37, 5);
  ASSERT_EQ(sym.size(), 3u);
  EXPECT_EQ(sym[1], 0.0);
  EXPECT_DOUBLE_EQ(sym[0], -sym[2]);
  for (double a : {0.013, 0.7, 3.0, 47.0, 1234.0}) {
    const double step = niceStep(0, a, 5);
    const double mant = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    EXPECT_TRUE(std::abs(mant - 1) < 1e-9 || std::abs(mant - 2) < 1e-9 || std::abs(mant - 5) < 1e-9)
        << a << " step " << step;
    const auto t = niceTicks(0, a, 5);
    EXPECT_GE(t.size(), 3u);
    EXPECT_LE(t.size(), 8u);
  }
  EXPECT_TRUE(niceTicks(1, 1, 5).empty());
  EXPECT_TRUE(niceTicks(0, std::nan(""), 5).empty());
  EXPECT_EQ(formatTick(0.2, 0.2), "0.2");
  EXPECT_EQ(formatTick(-0.2, 0.2), "\u22120.2");
  EXPECT_EQ(formatTick(-1e-17, 0.2), "0");
  EXPECT_EQ(formatTick(0.005, 0.005), "0.005");
  EXPECT_EQ(formatTick(20, 10), "20");
  EXPECT_EQ(formatTick(1.5, 0.5), "1.5");
}

TEST(Overlay, ColourBarGradientMatchesTheMap) {
  for (const std::string map : {"viridis", "diverging"}) {
    Image img(300, 420, Rgba{128, 128, 128, 255});
    const Rect bar{40, 80, 22, 300};
    const Rect foot = drawColourBar(img, font(), bar, map, -0.5, 0.5, "tangential velocity [m/s]");
    for (int k = 0; k < bar.h; ++k) {
      const Rgba want = colourMap(map, k / double(bar.h - 1));
      for (int x : {bar.x, bar.x + bar.w / 2, bar.right() - 1})
        ASSERT_EQ(img.at(x, bar.bottom() - 1 - k), want) << map << " k=" << k << " x=" << x;
    }
    // The footprint holds the bar, the tick labels and the label right of it.
    EXPECT_LE(foot.x, bar.x - 1);
    EXPECT_LE(foot.y, bar.y - 1);
    EXPECT_GE(foot.bottom(), bar.bottom() + 1);
    EXPECT_GT(foot.right(), bar.right() + 50);
    EXPECT_LT(foot.right(), bar.right() + 140);  // narrow: the label is rotated
    // The rotated label has ink in the column band right of the tick labels.
    int label_ink = 0;
    for (int y = bar.y; y < bar.bottom(); ++y)
      for (int x = foot.right() - 20; x < foot.right(); ++x) label_ink += img.at(x, y).r > 200;
    EXPECT_GT(label_ink, 100);
    EXPECT_EQ(foot, colourBarFootprint(font(), bar, -0.5, 0.5, "tangential velocity [m/s]"));
    // Outside the footprint nothing changed.
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (x < foot.x || x >= foot.right() || y < foot.y || y >= foot.bottom()) {
          ASSERT_EQ(img.at(x, y), (Rgba{128, 128, 128, 255})) << x << "," << y;
        }
  }
  // Horizontal: min at the left.
  Image img(400, 120, Rgba{0, 0, 0, 255});
  const Rect bar{30, 40, 256, 16};
  drawColourBar(img, font(), bar, "viridis", 0, 2.5, "speed |v| [m/s]", 6);
  for (int k = 0; k < bar.w; ++k)
    ASSERT_EQ(img.at(bar.x + k, bar.y + 8), colourMap("viridis", k / 255.0)) << k;
  EXPECT_THROW(drawColourBar(img, font(), bar, "nope", 0, 1, ""), InputError);
}

TEST(Overlay, DrawLineCoversTheLineOnly) {
  Image img(120, 100, Rgba{0, 0, 0, 255});
  const double x0 = 10, y0 = 12, x1 = 105, y1 = 70, w = 2;
  drawLine(img, x0, y0, x1, y1, w, Rgba{255, 255, 255, 255});
  const double dx = x1 - x0, dy = y1 - y0, len = std::hypot(dx, dy);
  double ink = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double s = std::clamp(((x - x0) * dx + (y - y0) * dy) / (len * len), 0.0, 1.0);
      const double d = std::hypot(x - x0 - s * dx, y - y0 - s * dy);
      const int v = img.at(x, y).r;
      ink += v / 255.0;
      if (d > w / 2 + 0.75) {
        EXPECT_EQ(v, 0) << "stray ink at " << x << "," << y << " d=" << d;
      }
      if (d < w / 2 - 0.5) {
        EXPECT_EQ(v, 255) << "hole at " << x << "," << y;
      }
    }
  // About width * length pixels of ink (plus the round caps).
  EXPECT_NEAR(ink, w * len + kPi * w * w / 4, 0.05 * w * len);

  // Integer coordinates hit pixel centres: a horizontal 1-px line is one row.
  Image row(50, 10, Rgba{0, 0, 0, 255});
  drawLine(row, 5, 4, 40, 4, 1, Rgba{255, 255, 255, 255});
  for (int x = 5; x <= 40; ++x) {
    EXPECT_EQ(row.at(x, 4).r, 255) << x;
    EXPECT_EQ(row.at(x, 3).r, 0) << x;
    EXPECT_EQ(row.at(x, 5).r, 0) << x;
  }
}

TEST(Overlay, DrawLineClips) {
  Image img(30, 20, Rgba{0, 0, 0, 255});
  const Rgba c{255, 0, 0, 255};
  drawLine(img, -100, -100, 200, 150, 3, c);
  drawLine(img, -1e9, 5, 1e9, 5, 1, c);
  drawLine(img, 100, 100, 200, 200, 4, c);  // entirely outside
  drawLine(img, 5, 5, 5, 5, 2, c);          // a dot
  drawLine(img, std::nan(""), 0, 3, 3, 1, c);
  EXPECT_EQ(img.pixels.size(), 30u * 20 * 4);
  EXPECT_EQ(img.at(15, 5).r, 255);
}

TEST(Overlay, FillRectBlendsAndClips) {
  Image img(20, 20, Rgba{0, 0, 0, 255});
  fillRect(img, {-5, -5, 10, 10}, Rgba{255, 255, 255, 128});
  EXPECT_NEAR(img.at(0, 0).r, 128, 1);
  EXPECT_NEAR(img.at(4, 4).r, 128, 1);
  EXPECT_EQ(img.at(5, 5).r, 0);
  fillRect(img, {15, 15, INT_MAX, INT_MAX}, Rgba{0, 255, 0, 255});
  EXPECT_EQ(img.at(19, 19), (Rgba{0, 255, 0, 255}));
}

TEST(Overlay, FrameTextPanel) {
  FrameTextInfo info;
  info.title = "default scene: toroidal regime";
  info.time = 1.25;
  info.frequency = 25.5;
  info.alpha_deg = 144;
  info.frame = 37;
  info.frame_count = 300;
  info.omega_t = 0.123;
  info.omega_r = -0.045;
  const auto lines = frameTextLines(info);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0], info.title);
  EXPECT_EQ(lines[1], "t = 1.2500 s");
  EXPECT_EQ(lines[2], "f = 25.5 Hz   \u03b1 = 144\u00b0");
  EXPECT_EQ(lines[3], "frame 37 / 300");
  EXPECT_EQ(lines[4], "\u03c9\u209c = 0.123 rad/s   \u03c9\u1d63 = \u22120.045 rad/s");
  EXPECT_TRUE(font().hasGlyph(0x209C));  // subscript t
  EXPECT_TRUE(font().hasGlyph(0x1D63));  // subscript r

  const Rgba bg{200, 210, 220, 255};
  for (Corner corner : {Corner::TopLeft, Corner::TopRight, Corner::BottomLeft, Corner::BottomRight}) {
    Image img(640, 360, bg);
    const Rect r = drawFrameText(img, font(), lines, corner);
    EXPECT_GE(r.x, 0);
    EXPECT_GE(r.y, 0);
    EXPECT_LE(r.right(), img.width);
    EXPECT_LE(r.bottom(), img.height);
    EXPECT_GT(r.w, font().width(info.title, 22));
    const bool left = corner == Corner::TopLeft || corner == Corner::BottomLeft;
    const bool top = corner == Corner::TopLeft || corner == Corner::TopRight;
    EXPECT_EQ(left ? r.x : img.width - r.right(), 12);
    EXPECT_EQ(top ? r.y : img.height - r.bottom(), 12);
    int outside = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if ((x < r.x || x >= r.right() || y < r.y || y >= r.bottom()) && !(img.at(x, y) == bg)) ++outside;
    EXPECT_EQ(outside, 0);
    EXPECT_LT(img.at(r.x + 1, r.y + 1).r, bg.r);  // the panel darkens
  }
  // A title far too wide for a small image is cut, and stays inside.
  Image small(160, 120, bg);
  const Rect r = drawFrameText(small, font(), {std::string(80, 'M'), "t = 0"}, Corner::TopRight);
  EXPECT_GE(r.x, 0);
  EXPECT_LE(r.right(), small.width);
  EXPECT_TRUE(drawFrameText(small, font(), {}).empty());
}

}  // namespace
}  // namespace panflow::render
