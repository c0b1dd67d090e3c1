// Colour maps and per-particle colours (all CPU).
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
#include "panflow/sim/kinematics.hpp"

namespace panflow::render {
namespace {

using analysis::bandColour;
using analysis::colourMap;
using analysis::colourMapNames;
using analysis::isColourMap;

Rgba hex(unsigned v) {
  return {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v), 255};
}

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
  const auto frame =
      ringFrame([&](const Vec3& r) { return Vec3(-omega * r.y(), omega * r.x(), 0); });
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
    for (std::size_t i = 0; i < first.size(); ++i)
      EXPECT_EQ(later[i], first[i]) << "particle " << i;
    // A fresh colourer sees the new positions.
    ParticleColours fresh(configFor(mode), kinematics());
    EXPECT_EQ(fresh.colours(g).front(), first.back());
  }
}

}  // namespace
}  // namespace panflow::render

namespace panflow::render {
namespace {

// A bed packed at the bottom with a thin gas above: 100 particles within
// 2 sigma of the bottom, 6 thrown up to 20 sigma. Equal slices of the height
// range would leave the top band the 6 saltating particles; equal counts
// give every band 106 / 5 = 21 or 22.
TEST(ParticleColours, TracerBandsHoldEqualCounts) {
  const sim::PanKinematics kin = kinematics();
  const sim::PanPose pose = kin.pose(0);
  const double sigma = 0.0115;
  sim::Frame f;
  for (int i = 0; i < 106; ++i) {
    const double h = i < 100 ? 0.5 * sigma + 1.5 * sigma * i / 99.0 : (10 + 2 * (i - 100)) * sigma;
    const double a = 2.4 * i;
    f.position.push_back(kin.toLab(pose, Vec3(0.05 * std::cos(a), 0.05 * std::sin(a), h)));
  }
  f.velocity.assign(f.position.size(), Vec3::Zero());
  f.spin.assign(f.position.size(), Vec3::Zero());
  ParticleColours pc(configFor(ColourMode::TracerHeight), kin);
  const std::vector<Rgba> colours = pc.colours(f);
  const std::vector<int> counts = pc.bandCounts();
  ASSERT_EQ(counts.size(), 5u);
  for (int c : counts) {
    EXPECT_GE(c, 21);
    EXPECT_LE(c, 22);
  }
  // Each particle's colour is its band's, and its height lies within the
  // band's edges; the edges ascend from the lowest to the highest height.
  const std::vector<double> v = pc.values(f);
  const std::vector<double>& e = pc.bandEdges();
  ASSERT_EQ(e.size(), 6u);
  EXPECT_DOUBLE_EQ(e.front(), *std::min_element(v.begin(), v.end()));
  EXPECT_DOUBLE_EQ(e.back(), *std::max_element(v.begin(), v.end()));
  std::vector<int> seen(5, 0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    int band = -1;
    for (int b = 0; b < 5; ++b)
      if (colours[i] == bandColour(b)) band = b;
    ASSERT_GE(band, 0) << "particle " << i;
    ++seen[band];
    EXPECT_GE(v[i], e[band] - 1e-12) << "particle " << i;
    EXPECT_LE(v[i], e[band + 1] + 1e-12) << "particle " << i;
  }
  EXPECT_EQ(seen, counts);
  // The saltating six share the top band with the top of the bed.
  EXPECT_LT(e[4], 2 * sigma);
  // The key: a heading that says so, one label per band in sigma.
  EXPECT_NE(pc.bandHeading().find("equal counts"), std::string::npos);
  const std::vector<std::string> labels = pc.bandLabels(sigma);
  ASSERT_EQ(labels.size(), 5u);
  EXPECT_NE(labels.front().find("(bottom)"), std::string::npos);
  EXPECT_NE(labels.back().find("(top)"), std::string::npos);
  EXPECT_NE(labels.back().find("20.00 \u03c3"), std::string::npos) << labels.back();

  // A configured range asks for its own edges: equal slices of it.
  RenderConfig rc = configFor(ColourMode::TracerHeight);
  rc.colour_min = 0;
  rc.colour_max = 20 * sigma;
  ParticleColours sliced(rc, kin);
  sliced.colours(f);
  EXPECT_FALSE(sliced.equalCountBands());
  EXPECT_NEAR(sliced.bandEdges()[1], 4 * sigma, 1e-12);
  EXPECT_EQ(sliced.bandCounts()[0], 100);  // the whole bed is below 4 sigma
}

}  // namespace
}  // namespace panflow::render
