// Renderer: geometry of the picture (spheres where project() says, with the
// analytic radius, occlusion, the pan rim at its M1 pose, the empty pan) and
// shader error reporting. PANFLOW_RENDER_SAMPLES=<dir> also writes sample
// figures there (for looking at them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/io/png.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/context.hpp"
#include "panflow/render/renderer.hpp"
#include "panflow/sim/initial.hpp"

namespace panflow::render {
namespace {

std::shared_ptr<GlContext> sharedContext() {
  static std::shared_ptr<GlContext> context = createHeadlessContext();
  return context;
}

int colourDistance(Rgba a, Rgba b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

const char* presetName(CameraPreset p) {
  switch (p) {
    case CameraPreset::Oblique:
      return "oblique";
    case CameraPreset::Top:
      return "top";
    case CameraPreset::Side:
      return "side";
    case CameraPreset::Free:
      return "free";
    case CameraPreset::CutAway:
      return "cut-away";
  }
  return "?";
}

RenderConfig configFor(CameraPreset preset, int w = 960, int h = 540) {
  RenderConfig rc;
  rc.width = w;
  rc.height = h;
  rc.camera.preset = preset;
  if (preset == CameraPreset::Free) {
    rc.camera.eye = Vec3(0.22, -0.26, 0.40);
    rc.camera.target = Vec3(0.0, 0.0, 0.01);
    rc.camera.fov_deg = 40;
  }
  return rc;
}

// configFor() with `samples` per pixel (multisampled when more than one).
RenderConfig sampledConfigFor(CameraPreset preset, int samples, int w = 960, int h = 540) {
  RenderConfig rc = configFor(preset, w, h);
  rc.samples = samples;
  return rc;
}

void maybeWrite(const std::string& name, const Image& image) {
  if (const char* dir = std::getenv("PANFLOW_RENDER_SAMPLES"))
    io::writePng(std::string(dir) + "/" + name, image);
}

// The run of pixels differing from `reference` by more than `threshold`
// along a row (dx=1) or column (dy=1) through (x, y): [first, last].
std::optional<std::pair<int, int>> run(const Image& image, const Image& reference, int x, int y,
                                       bool row, int threshold = 40) {
  auto differs = [&](int i) {
    const int px = row ? i : x, py = row ? y : i;
    return colourDistance(image.at(px, py), reference.at(px, py)) > threshold;
  };
  const int c = row ? x : y, n = row ? image.width : image.height;
  if (!differs(c)) return std::nullopt;
  int a = c, b = c;
  while (a > 0 && differs(a - 1)) --a;
  while (b < n - 1 && differs(b + 1)) ++b;
  return std::make_pair(a, b);
}

const std::vector<CameraPreset> kPresets = {CameraPreset::Oblique, CameraPreset::Top,
                                            CameraPreset::Side, CameraPreset::Free};
// With the cut-away, which draws only the far half of the pan.
const std::vector<CameraPreset> kAllPresets = {CameraPreset::Oblique, CameraPreset::Top,
                                               CameraPreset::Side, CameraPreset::Free,
                                               CameraPreset::CutAway};
const FrameMargins kMargins{150, 90, 120, 20};

constexpr double kTime = 0.0131;  // pan well into its orbit (period 1/25.5 s)

}  // namespace

TEST(Renderer, SphereAtProjectedCentreWithAnalyticRadius) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  for (CameraPreset preset : kAllPresets) {
    for (int variant = 0; variant < 4; ++variant) {
      // 0: plain, 1: follow_pan, 2: 4x MSAA (oblique only), 3: frame margins
      const bool follow = variant == 1;
      if (variant == 2 && preset != CameraPreset::Oblique) continue;
      {
        RenderConfig rc = configFor(preset);
        rc.camera.follow_pan = follow;
        rc.samples = variant == 2 ? 4 : 1;
        if (variant == 3) rc.margins = kMargins;
        Renderer r(rc, sim, sharedContext());
        const sim::PanPose pose = r.kinematics().pose(kTime);
        sim::Frame empty;
        empty.time = kTime;
        const Image reference = r.render(empty, {});
        // Off the view axis on purpose, resting on the bottom.
        for (const Vec3& pan_point :
             {Vec3(2 * sigma, 1 * sigma, 0.5 * sigma), Vec3(-5 * sigma, 3 * sigma, 0.5 * sigma)}) {
          sim::Frame f = empty;
          const Vec3 p = r.kinematics().toLab(pose, pan_point);
          f.position = {p};
          const Image image = r.render(f, {Rgba{220, 30, 30, 255}});
          maybeWrite(
              std::string("sphere_") + presetName(preset) + (follow ? "_follow" : "") + ".png",
              image);
          const Eigen::Vector2d c = r.project(p, kTime);
          const double radius = r.projectedRadius(p, r.particleRadius(), kTime);
          SCOPED_TRACE(std::string(presetName(preset)) + (follow ? " follow" : "") +
                       (variant == 2 ? " msaa" : "") + (variant == 3 ? " margins" : "") + " at " +
                       std::to_string(c.x()) + ", " + std::to_string(c.y()) + " radius " +
                       std::to_string(radius));
          ASSERT_GT(radius, 4);
          const int x = int(std::floor(c.x())), y = int(std::floor(c.y()));
          ASSERT_TRUE(image.contains(x, y));
          for (bool row : {true, false}) {
            const auto span = run(image, reference, x, y, row);
            ASSERT_TRUE(span.has_value()) << (row ? "row" : "column");
            const double centre = 0.5 * (span->first + span->second + 1);
            const double half = 0.5 * (span->second - span->first + 1);
            EXPECT_NEAR(centre, row ? c.x() : c.y(), 1.0) << (row ? "row" : "column");
            EXPECT_NEAR(half, radius, 1.0) << (row ? "row" : "column");
          }
          // The centre pixel is the sphere's colour, shaded (red dominates).
          const Rgba mid = image.at(x, y);
          EXPECT_GT(int(mid.r), int(mid.g) + 60);
          if (variant > 0) break;
        }
      }
    }
  }
}

// The square drawn for a sphere holds all of its antialiased edge, wherever
// the sphere falls within a pixel: seen from above (orthographic, so the
// silhouette is a circle of the analytic radius R), every pixel whose centre
// is within R + 0.3 pixels of the sphere's centre (edge coverage 0.2 or more)
// shows the sphere.
TEST(Renderer, SphereSquareHoldsTheWholeEdge) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  Renderer r(configFor(CameraPreset::Top), sim, sharedContext());
  const sim::PanPose pose = r.kinematics().pose(kTime);
  sim::Frame empty;
  empty.time = kTime;
  const Image reference = r.render(empty, {});
  // 25 positions a little over a tenth of a pixel apart in x and y.
  for (int k = 0; k < 25; ++k) {
    sim::Frame f = empty;
    const Vec3 p = r.kinematics().toLab(
        pose, Vec3((0.013 * (k % 5)) * sigma, (0.011 * (k / 5)) * sigma, 0.5 * sigma));
    f.position = {p};
    const Image image = r.render(f, {Rgba{220, 30, 30, 255}});
    const Eigen::Vector2d c = r.project(p, kTime);
    const double radius = r.projectedRadius(p, r.particleRadius(), kTime), reach = radius + 0.3;
    ASSERT_GT(radius, 4);
    int inside = 0, missing = 0;
    for (int y = int(std::floor(c.y() - reach)); y <= int(std::ceil(c.y() + reach)); ++y)
      for (int x = int(std::floor(c.x() - reach)); x <= int(std::ceil(c.x() + reach)); ++x) {
        if ((Eigen::Vector2d(x + 0.5, y + 0.5) - c).norm() >= reach) continue;
        ++inside;
        if (colourDistance(image.at(x, y), reference.at(x, y)) == 0) ++missing;
      }
    EXPECT_GT(inside, 50);
    EXPECT_EQ(missing, 0) << "at " << c.x() << ", " << c.y() << " radius " << radius;
  }
}

// Multisampled, a fragment's colour goes only to the samples its primitive
// covers: the sphere's square must hold every sample of each pixel the
// fragment shader keeps, else the resolved edge mixes in the background where
// the single-sampled frame has the sphere's coverage. The shading is per
// pixel either way, so both frames agree to the resolve's rounding.
TEST(Renderer, MultisampledSphereEdgeMatchesTheSingleSampledOne) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  RenderConfig single = configFor(CameraPreset::Top), multi = single;
  multi.samples = 4;
  Renderer r1(single, sim, sharedContext()), r4(multi, sim, sharedContext());
  if (r4.samples() < 2) GTEST_SKIP() << "no multisampling in this driver";
  const sim::PanPose pose = r1.kinematics().pose(kTime);
  sim::Frame f;
  f.time = kTime;
  const Image empty = r1.render(f, {});
  // 25 positions a little over a tenth of a pixel apart in x and y.
  for (int k = 0; k < 25; ++k) {
    const Vec3 p = r1.kinematics().toLab(
        pose, Vec3((0.013 * (k % 5)) * sigma, (0.011 * (k / 5)) * sigma, 0.5 * sigma));
    f.position = {p};
    const Image a = r1.render(f, {Rgba{220, 30, 30, 255}});
    const Image b = r4.render(f, {Rgba{220, 30, 30, 255}});
    const Eigen::Vector2d c = r1.project(p, kTime);
    const double reach = r1.projectedRadius(p, r1.particleRadius(), kTime) + 2.0;
    int shown = 0, worst = 0;
    for (int y = int(std::floor(c.y() - reach)); y <= int(std::ceil(c.y() + reach)); ++y)
      for (int x = int(std::floor(c.x() - reach)); x <= int(std::ceil(c.x() + reach)); ++x) {
        worst = std::max(worst, colourDistance(a.at(x, y), b.at(x, y)));
        if (colourDistance(a.at(x, y), empty.at(x, y)) > 0) ++shown;
      }
    EXPECT_GT(shown, 50);
    EXPECT_LE(worst, 1) << "at " << c.x() << ", " << c.y();
  }
}

// A sphere whose centre is just outside the frame still shows its visible
// part (GL drops a point sprite whose centre is outside, so such a frame is
// drawn with four corners per sphere), and the other spheres look the same
// either way.
TEST(Renderer, SphereCutByTheFrameEdgeShowsItsVisiblePart) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  Renderer r(configFor(CameraPreset::Oblique), sim, sharedContext());
  const sim::PanPose pose = r.kinematics().pose(kTime);
  sim::Frame frame;
  frame.time = kTime;
  const Image empty = r.render(frame, {});
  const Vec3 middle = r.kinematics().toLab(pose, Vec3(2 * sigma, 1 * sigma, 0.5 * sigma));
  const double radius = r.projectedRadius(middle, r.particleRadius(), kTime);
  ASSERT_GT(radius, 4);
  // Along the camera's right vector (same depth) until the centre is 0.4
  // radii left of the frame.
  const Vec3 right = r.viewMatrix(kTime).block<1, 3>(0, 0).transpose();
  double lo = -10 * sim.pan.radius, hi = 0;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (r.project(middle + mid * right, kTime).x() < -0.4 * radius ? lo : hi) = mid;
  }
  const Vec3 edge = middle + hi * right;
  const Eigen::Vector2d edge_px = r.project(edge, kTime), middle_px = r.project(middle, kTime);
  ASSERT_NEAR(edge_px.x(), -0.4 * radius, 0.01);
  ASSERT_TRUE(empty.contains(0, int(edge_px.y())));
  const Rgba red{220, 30, 30, 255};
  frame.position = {middle};
  const Image alone = r.render(frame, {red});
  frame.position = {middle, edge};
  const Image both = r.render(frame, {red, red});
  const int y = int(std::floor(edge_px.y()));
  for (int x = 0; x < int(0.6 * radius) - 1; ++x)
    EXPECT_GT(colourDistance(both.at(x, y), empty.at(x, y)), 40) << "x " << x;
  int differing = 0;
  const int reach = int(radius) + 3;
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx) {
      const int px = int(middle_px.x()) + dx, py = int(middle_px.y()) + dy;
      differing += colourDistance(alone.at(px, py), both.at(px, py)) > 0;
    }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(colourDistance(alone.at(int(middle_px.x()), int(middle_px.y())),
                           empty.at(int(middle_px.x()), int(middle_px.y()))),
            40);
}

TEST(Renderer, NearerSphereOccludesFartherOne) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  for (CameraPreset preset : kPresets) {
    SCOPED_TRACE(presetName(preset));
    Renderer r(configFor(preset), sim, sharedContext());
    const CameraState cam = r.camera(kTime);
    const sim::PanPose pose = r.kinematics().pose(kTime);
    const Vec3 far = r.kinematics().toLab(pose, Vec3(1 * sigma, 2 * sigma, 0.5 * sigma));
    // One diameter and a half nearer the camera, shifted sideways by 0.6 sigma.
    const Vec3 toward =
        cam.orthographic ? (cam.eye - cam.target).normalized() : (cam.eye - far).normalized();
    Vec3 side = toward.cross(Vec3::UnitZ());
    if (side.norm() < 1e-6) side = Vec3::UnitX();
    side.normalize();
    const Vec3 near = far + 1.5 * sigma * toward + 0.6 * sigma * side;
    const Rgba red{220, 30, 30, 255}, blue{30, 60, 220, 255};
    for (bool near_first : {true, false}) {
      sim::Frame f;
      f.time = kTime;
      f.position = near_first ? std::vector<Vec3>{near, far} : std::vector<Vec3>{far, near};
      const Image image =
          r.render(f, near_first ? std::vector<Rgba>{red, blue} : std::vector<Rgba>{blue, red});
      maybeWrite(std::string("occlusion_") + presetName(preset) + ".png", image);
      // Overlap: halfway between the projected centres (inside both silhouettes).
      const Eigen::Vector2d pn = r.project(near, kTime), pf = r.project(far, kTime);
      const Eigen::Vector2d mid = 0.5 * (pn + pf);
      const Rgba at_mid = image.at(int(mid.x()), int(mid.y()));
      EXPECT_GT(int(at_mid.r), int(at_mid.b) + 60) << "overlap pixel is not the near (red) sphere";
      // The far sphere shows on its side away from the near one.
      const Eigen::Vector2d away =
          pf + 0.8 * r.projectedRadius(far, r.particleRadius(), kTime) * (pf - pn).normalized();
      const Rgba at_far = image.at(int(away.x()), int(away.y()));
      EXPECT_GT(int(at_far.b), int(at_far.r) + 60)
          << "far (blue) sphere not visible beside the near one";
    }
  }
}

TEST(Renderer, PanRimWhereThePoseSays) {
  sim::SimConfig sim;
  const double R = sim.pan.radius;
  for (CameraPreset preset : kPresets) {
    for (double t : {0.0, kTime, 0.027}) {
      SCOPED_TRACE(std::string(presetName(preset)) + " t = " + std::to_string(t));
      RenderConfig rc = configFor(preset);
      Renderer r(rc, sim, sharedContext());
      rc.show_wall = false;
      Renderer bare(rc, sim, sharedContext());
      sim::Frame f;
      f.time = t;
      const Image image = r.render(f, {});
      const Image no_wall = bare.render(f, {});
      maybeWrite(
          std::string("rim_") + presetName(preset) + "_" + std::to_string(int(t * 1e4)) + ".png",
          image);
      const sim::PanPose pose = r.kinematics().pose(t);
      int checked = 0;
      for (int k = 0; k < 8; ++k) {
        const double a = 2 * kPi * (k + 0.5) / 8;
        const Vec3 rim =
            r.kinematics().toLab(pose, Vec3(R * std::cos(a), R * std::sin(a), r.wallHeight()));
        const Eigen::Vector2d p = r.project(rim, t);
        const int x = int(std::floor(p.x())), y = int(std::floor(p.y()));
        ASSERT_TRUE(image.contains(x, y)) << "rim point " << k << " outside the frame";
        const Rgba px = image.at(x, y), bg = r.backgroundAt(y);
        EXPECT_GT(colourDistance(px, bg), 30) << "rim point " << k;
        // The rim is dark grey: darker than the background and the bottom.
        EXPECT_LT(int(px.g) + 40, int(bg.g)) << "rim point " << k;
        // Seen from the top the wall's top and bottom rims coincide; from
        // elsewhere the top rim is not in the picture without the wall.
        if (preset != CameraPreset::Top) {
          EXPECT_GT(colourDistance(px, no_wall.at(x, y)), 30) << "rim point " << k;
        }
        ++checked;
      }
      EXPECT_EQ(checked, 8);
      // Seen from the top, the rim of another pose (half a period later: C
      // moved by 2 A_c = sigma) is not where this one's is.
      if (preset == CameraPreset::Top) {
        const sim::PanPose other = r.kinematics().pose(t + 0.5 * r.kinematics().period());
        const Vec3 d = (other.centre - pose.centre).normalized();
        for (double s : {-1.0, 1.0}) {
          const double a = std::atan2(s * d.y(), s * d.x());
          const Vec3 rim =
              r.kinematics().toLab(other, Vec3(R * std::cos(a), R * std::sin(a), r.wallHeight()));
          const Eigen::Vector2d p = r.project(rim, t);
          const int x = int(std::floor(p.x())), y = int(std::floor(p.y()));
          EXPECT_LT(colourDistance(image.at(x, y), no_wall.at(x, y)), 30)
              << "rim of the other pose found";
        }
      }
    }
  }
}

TEST(Renderer, EmptyPanShowsBottomAndBackgroundCorners) {
  sim::SimConfig sim;
  for (CameraPreset preset : kPresets) {
    SCOPED_TRACE(presetName(preset));
    Renderer r(configFor(preset), sim, sharedContext());
    sim::Frame f;
    f.time = kTime;
    const Image image = r.render(f, {});
    ASSERT_EQ(image.width, 960);
    ASSERT_EQ(image.height, 540);
    maybeWrite(std::string("empty_") + presetName(preset) + ".png", image);
    const Vec3 C = r.kinematics().pose(kTime).centre;
    const Eigen::Vector2d c = r.project(C, kTime);
    const int x = int(c.x()), y = int(c.y());
    ASSERT_TRUE(image.contains(x, y));
    EXPECT_GT(colourDistance(image.at(x, y), r.backgroundAt(y)), 30);
    for (auto [cx, cy] : {std::pair{1, 1}, {958, 1}, {1, 538}, {958, 538}, {480, 1}}) {
      EXPECT_LE(colourDistance(image.at(cx, cy), r.backgroundAt(cy)), 2) << cx << ", " << cy;
      EXPECT_EQ(image.at(cx, cy).a, 255);
    }
    // The gradient: lighter at the top.
    EXPECT_GT(int(image.at(1, 1).g), int(image.at(1, 538).g) + 10);
  }
}

// The movie reads frames back as B, G, R, A (the layout its overlay and
// encoder take): the same pixels as the RGBA read-back, with and without
// multisampling, rows top-down in both.
TEST(Renderer, BgraReadBackHoldsTheSamePixels) {
  sim::SimConfig sim;
  for (int samples : {1, 4}) {
    SCOPED_TRACE("samples " + std::to_string(samples));
    RenderConfig rc = sampledConfigFor(CameraPreset::Oblique, samples);
    Renderer r(rc, sim, sharedContext());
    const sim::PanPose pose = r.kinematics().pose(kTime);
    sim::Frame f;
    f.time = kTime;
    f.position = {
        r.kinematics().toLab(pose, Vec3(2 * sim.material.sigma, 0, 0.5 * sim.material.sigma))};
    const std::vector<Rgba> colours = {Rgba{220, 30, 30, 255}};
    const Image rgba = r.render(f, colours);
    const Image bgra = r.render(f, colours, {}, PixelLayout::Bgra);
    EXPECT_EQ(rgba.layout, PixelLayout::Rgba);
    ASSERT_EQ(bgra.layout, PixelLayout::Bgra);
    ASSERT_EQ(bgra.width, rgba.width);
    ASSERT_EQ(bgra.height, rgba.height);
    EXPECT_NE(bgra.pixels, rgba.pixels);  // red and blue differ in this frame
    EXPECT_TRUE(withLayout(bgra, PixelLayout::Rgba).pixels == rgba.pixels);
    // The sphere, where project() puts it: red in either layout.
    const Eigen::Vector2d c = r.project(f.position[0], kTime);
    const Rgba centre = bgra.at(int(c.x()), int(c.y()));
    EXPECT_GT(int(centre.r), int(centre.b) + 60);
  }
}

// render() in its three steps, the next frame prepared while the one before
// is still drawn (as the movie does): the same pixels as render() for each
// frame. Two different frames (times, beds, colours, scene arrows), so that
// a step that took the wrong frame's data would show; steps out of order
// are refused.
TEST(Renderer, NextFramePreparedBeforeTheReadBackKeepsThePixels) {
  sim::SimConfig sim;
  for (int samples : {1, 4}) {
    SCOPED_TRACE("samples " + std::to_string(samples));
    RenderConfig rc = sampledConfigFor(CameraPreset::Oblique, samples);
    Renderer r(rc, sim, sharedContext());
    sim::Frame a, b;
    a.time = kTime, b.time = kTime + 0.01;
    a.position = sim::makeRandomBed(sim, 0.4, 1).position;
    b.position = sim::makeRandomBed(sim, 0.4, 2).position;
    b.position.resize(b.position.size() / 2);
    const std::vector<Rgba> colours_a(a.position.size(), Rgba{200, 60, 40, 255});
    const std::vector<Rgba> colours_b(b.position.size(), Rgba{40, 90, 210, 255});
    const double sigma = sim.material.sigma;
    const std::vector<SceneArrow> arrows_a = {
        {Vec3(-3 * sigma, 0, 2 * sigma), Vec3(3 * sigma, 0, 2 * sigma)}};
    const Image want_a = r.render(a, colours_a, arrows_a);
    const std::size_t drawn_a = r.spheresDrawn();
    const Image want_b = r.render(b, colours_b);
    ASSERT_NE(want_a.pixels, want_b.pixels);

    EXPECT_THROW(r.submit(), Error) << "nothing prepared";
    EXPECT_THROW(r.readBackSubmitted(), Error) << "nothing submitted";
    r.prepare(a, colours_a, arrows_a);
    EXPECT_EQ(r.spheresDrawn(), drawn_a);
    r.submit();
    r.prepare(b, colours_b);
    EXPECT_THROW(r.submit(), Error) << "the frame before is not read back";
    EXPECT_TRUE(r.readBackSubmitted().pixels == want_a.pixels);
    r.submit();
    EXPECT_TRUE(r.readBackSubmitted().pixels == want_b.pixels);
  }
}

// Every way of reading a frame back gives the same top-down image: the
// colour buffer kept in either byte order (config.read_back), read in either
// layout, its rows put top-down by GL_MESA_pack_invert or swapped after
// reading (config.without_pack_invert: as on drivers without that
// extension), into a new image or into a reused buffer of any size, with and
// without multisampling.
TEST(Renderer, EveryReadBackGivesTheSameImage) {
  sim::SimConfig sim;
  for (int samples : {1, 4}) {
    SCOPED_TRACE("samples " + std::to_string(samples));
    RenderConfig rc = sampledConfigFor(CameraPreset::Oblique, samples, 480, 270);
    Renderer reference(rc, sim, sharedContext());
    const sim::PanPose pose = reference.kinematics().pose(kTime);
    sim::Frame f;
    f.time = kTime;
    f.position = {reference.kinematics().toLab(
        pose, Vec3(2 * sim.material.sigma, 0, 0.5 * sim.material.sigma))};
    const std::vector<Rgba> colours = {Rgba{220, 30, 30, 255}};
    const Image expected = reference.render(f, colours);
    ASSERT_EQ(expected.layout, PixelLayout::Rgba);
    // Top-down: the red sphere where project() puts it, the background's
    // lighter end in the top row.
    const Eigen::Vector2d c = reference.project(f.position[0], kTime);
    const Rgba centre = expected.at(int(c.x()), int(c.y()));
    EXPECT_GT(int(centre.r), int(centre.b) + 60);
    EXPECT_LE(colourDistance(expected.at(1, 1), reference.backgroundAt(1)), 2);
    EXPECT_GT(int(expected.at(1, 1).g), int(expected.at(1, rc.height - 2).g) + 10);

    for (PixelLayout stored : {PixelLayout::Rgba, PixelLayout::Bgra})
      for (bool swap_rows : {false, true}) {
        SCOPED_TRACE(std::string(stored == PixelLayout::Bgra ? "kept as BGRA" : "kept as RGBA") +
                     (swap_rows ? ", rows swapped" : ", pack invert"));
        RenderConfig config = rc;
        config.read_back = stored;
        config.without_pack_invert = swap_rows;
        Renderer r(config, sim, sharedContext());
        for (PixelLayout layout : {PixelLayout::Rgba, PixelLayout::Bgra}) {
          // Reused buffers: the frame's size filled with other bytes, a
          // larger one and a smaller one.
          std::vector<Image> reused;
          reused.push_back(r.render(f, colours, {}, layout));
          for (auto [w, h] : {std::pair{rc.width, rc.height}, {rc.width + 7, rc.height}, {9, 4}})
            reused.push_back(
                r.render(f, colours, {}, layout, Image(w, h, Rgba{1, 2, 3, 4}, layout)));
          for (const Image& image : reused) {
            EXPECT_EQ(image.layout, layout);
            ASSERT_EQ(image.width, rc.width);
            ASSERT_EQ(image.height, rc.height);
            EXPECT_TRUE(withLayout(image, PixelLayout::Rgba).pixels == expected.pixels);
          }
        }
      }
  }
}

TEST(Renderer, ProjectMatchesTheMatrices) {
  sim::SimConfig sim;
  for (CameraPreset preset : kPresets) {
    RenderConfig rc = configFor(preset);
    rc.camera.follow_pan = true;
    Renderer r(rc, sim, sharedContext());
    const Vec3 p(0.03, -0.02, 0.01);
    const Eigen::Vector4d q = r.projectionMatrix(kTime) * r.viewMatrix(kTime) * p.homogeneous();
    const Eigen::Vector2d e((q.x() / q.w() + 1) * 480, (1 - q.y() / q.w()) * 270);
    EXPECT_LT((r.project(p, kTime) - e).norm(), 1e-9);
    // follow_pan: the pan centre stays put in the picture.
    const Eigen::Vector2d c0 = r.project(r.kinematics().pose(0.0).centre, 0.0);
    const Eigen::Vector2d c1 = r.project(r.kinematics().pose(kTime).centre, kTime);
    EXPECT_LT((c0 - c1).norm(), 1e-6) << presetName(preset);
  }
}

TEST(Renderer, ColoursMustMatchAndAlphaZeroHides) {
  sim::SimConfig sim;
  Renderer r(configFor(CameraPreset::Top), sim, sharedContext());
  sim::Frame f;
  f.time = kTime;
  f.position = {
      r.kinematics().toLab(r.kinematics().pose(kTime), Vec3(0, 0, 0.5 * sim.material.sigma))};
  EXPECT_THROW(r.render(f, {Rgba{}, Rgba{}}), Error);
  const Image hidden = r.render(f, {Rgba{255, 0, 0, 0}});
  sim::Frame empty;
  empty.time = kTime;
  EXPECT_EQ(hidden.pixels, r.render(empty, {}).pixels);
}

TEST(Renderer, GuidesArrowPointsToTheLowSide) {
  sim::SimConfig sim;
  RenderConfig rc = configFor(CameraPreset::Top);
  Renderer plain(rc, sim, sharedContext());
  rc.show_guides = true;
  Renderer guided(rc, sim, sharedContext());
  sim::Frame f;
  f.time = kTime;
  const Image a = plain.render(f, {}), b = guided.render(f, {});
  maybeWrite("guides_top.png", b);
  const sim::PanPose pose = guided.kinematics().pose(kTime);
  Vec3 low(pose.normal.x(), pose.normal.y(), 0);
  low.normalize();
  // The low side: the bottom plane's height falls along the horizontal part of n.
  const Vec3 C = pose.centre, R = sim.pan.radius * low;
  const double z_low =
      (sim.pan.orbit_radius * std::sin(sim.pan.tilt) * std::cos(sim.pan.phase_shift) -
       pose.normal.dot(C + R)) /
      pose.normal.z();
  EXPECT_LT(z_low, 0);
  for (double f_along : {0.2, 0.4}) {
    const Eigen::Vector2d on = guided.project(C + f_along * R, kTime);
    const Eigen::Vector2d off = guided.project(C - f_along * R, kTime);
    const Rgba p_on = b.at(int(on.x()), int(on.y()));
    EXPECT_GT(colourDistance(p_on, a.at(int(on.x()), int(on.y()))), 60)
        << "no arrow at " << f_along;
    EXPECT_GT(int(p_on.r), int(p_on.b) + 60);  // the arrow is red
    EXPECT_LE(colourDistance(b.at(int(off.x()), int(off.y())), a.at(int(off.x()), int(off.y()))), 2)
        << "arrow on the high side at " << f_along;
  }
}

TEST(Renderer, LidAndWallHeight) {
  sim::SimConfig sim;
  RenderConfig rc = configFor(CameraPreset::Oblique);
  {
    Renderer r(rc, sim, sharedContext());  // automatic: from the bed depth, at least 3 sigma
    EXPECT_GE(r.wallHeight(), 3 * sim.material.sigma);
    EXPECT_LT(r.wallHeight(), sim.pan.lid_height);
  }
  rc.wall_height = 0.05;
  EXPECT_DOUBLE_EQ(Renderer(rc, sim, sharedContext()).wallHeight(), 0.05);
  rc.wall_height = 0;
  rc.show_lid = true;
  Renderer r(rc, sim, sharedContext());
  EXPECT_DOUBLE_EQ(r.wallHeight(), sim.pan.lid_height);
  sim::Frame f;
  f.time = kTime;
  const Image image = r.render(f, {});
  maybeWrite("lid_oblique.png", image);
  const sim::PanPose pose = r.kinematics().pose(kTime);
  for (int k = 0; k < 6; ++k) {  // the lid's rim, where the pose puts it, is in the picture
    const double a = 2 * kPi * (k + 0.25) / 6;
    const Vec3 p = r.kinematics().toLab(
        pose, Vec3(sim.pan.radius * std::cos(a), sim.pan.radius * std::sin(a), sim.pan.lid_height));
    const Eigen::Vector2d q = r.project(p, kTime);
    ASSERT_TRUE(image.contains(int(q.x()), int(q.y())));
    EXPECT_LT(int(image.at(int(q.x()), int(q.y())).g) + 40, int(r.backgroundAt(int(q.y())).g)) << k;
  }
}

TEST(Renderer, OwnContextAndBadCameras) {
  sim::SimConfig sim;
  RenderConfig rc = configFor(CameraPreset::Oblique, 64, 48);
  Renderer r(rc, sim);  // its own OSMesa context
  EXPECT_NE(r.context().description().find("OSMesa"), std::string::npos);
  sim::Frame f;
  EXPECT_EQ(r.render(f, {}).pixels.size(), std::size_t(64 * 48 * 4));
  rc.camera.preset = CameraPreset::Free;
  rc.camera.fov_deg = 0;
  EXPECT_THROW(Renderer(rc, sim, sharedContext()), InputError);
  rc.camera.fov_deg = 30;
  rc.camera.eye = rc.camera.target;
  EXPECT_THROW(Renderer(rc, sim, sharedContext()), InputError);
  rc = configFor(CameraPreset::Top, 8, 8);
  EXPECT_THROW(Renderer(rc, sim, sharedContext()), InputError);
}

TEST(Context, ShaderSyntaxErrorNamesTheFile) {
  auto context = sharedContext();
  context->makeCurrent();
  EXPECT_NE(context->description().find("OSMesa"), std::string::npos);
  try {
    compileShader(
        "broken.frag.glsl",
        "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0) this is not glsl; }\n");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("broken.frag.glsl"), std::string::npos) << what;
    EXPECT_NE(what.find("error"), std::string::npos) << what;  // the driver's log
  }
  // A link error (the fragment stage reads a varying nobody writes) names both files.
  const std::string vs = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n";
  const std::string fs =
      "#version 330 core\nin vec3 v_missing;\nout vec4 c;\nvoid main() { c = vec4(v_missing, 1.0); "
      "}\n";
  try {
    linkProgram("a.vert.glsl", vs, "b.frag.glsl", fs);
    // Some drivers accept unmatched inputs; then there is nothing to test.
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("a.vert.glsl"), std::string::npos) << what;
    EXPECT_NE(what.find("b.frag.glsl"), std::string::npos) << what;
  }
  EXPECT_THROW(compileShader("noextension", "void main() {}"), Error);
  EXPECT_THROW(linkProgram("missing.vert.glsl", "sphere.frag.glsl"), Error);
  EXPECT_NE(embeddedShader("sphere.vert.glsl"), nullptr);
}

TEST(Context, SharedShaderCodeIsIncludedWhenEmbedded) {
  // glass.vert.glsl includes the pan's vertex placement and its lighting.
  const std::string glass = embeddedShader("glass.vert.glsl");
  EXPECT_EQ(glass.find("#include"), std::string::npos);
  EXPECT_NE(glass.find("vec4 placePanVertex()"), std::string::npos);
  EXPECT_NE(glass.find("vec3 litPan("), std::string::npos);
  EXPECT_EQ(glass.rfind("#version 330 core", 0), 0u);  // still the first line
  // The shared pieces are not shaders of their own.
  EXPECT_EQ(embeddedShader("shading.glsl"), nullptr);
  EXPECT_EQ(embeddedShader("pan_vertex.glsl"), nullptr);
}

TEST(Renderer, SampleFigures) {
  const char* dir = std::getenv("PANFLOW_RENDER_SAMPLES");
  if (!dir) GTEST_SKIP() << "set PANFLOW_RENDER_SAMPLES=<dir> to write sample figures";
  for (bool big : {false, true}) {
    sim::SimConfig sim;
    if (big) {
      sim.particles = 15000;
      sim.pan.radius = 33 * sim.material.sigma;
    }
    const sim::ParticleState st = sim::makeRandomBed(sim, 0.35, 1);
    sim::Frame f;
    f.time = sim.pan.drive_start;  // the pose the bed was made in
    f.position = st.position;
    for (CameraPreset preset : kPresets) {
      RenderConfig rc = configFor(preset, 1280, 720);
      rc.colour = ColourMode::Height;  // the movie's own height colouring
      const std::vector<Rgba> colours = ParticleColours(rc, sim::PanKinematics(sim.pan)).colours(f);
      rc.show_guides = true;
      Renderer r(rc, sim, sharedContext());
      io::writePng(
          std::string(dir) + "/bed" + (big ? "15000_" : "2175_") + presetName(preset) + ".png",
          r.render(f, colours));
    }
  }
}

}  // namespace panflow::render

namespace panflow::render {
namespace {

// The arrow for the pan's sense of rotation: M1 turns the pan
// counter-clockwise seen from above, so for every preset camera (all look
// from above the bottom plane) the arc's projection turns clockwise in pixel
// coordinates (y down), its middle lies below the pan's image (on the side
// facing the camera) and the arc stays inside the frame. A static pan has
// no arrow.
TEST(Renderer, OrbitArrowTurnsCounterClockwiseSeenFromAbove) {
  sim::SimConfig sim;
  for (CameraPreset preset : {CameraPreset::Oblique, CameraPreset::Top, CameraPreset::Side}) {
    RenderConfig rc = configFor(preset);
    Renderer renderer(rc, sim, sharedContext());
    const double t = sim.pan.drive_start + 0.01;
    const std::vector<Eigen::Vector2d> path = renderer.orbitArrowPath(t);
    ASSERT_GE(path.size(), 3u) << presetName(preset);
    // Signed turning of the polyline; in y-down pixels clockwise is negative.
    double turning = 0;
    for (std::size_t k = 1; k + 1 < path.size(); ++k) {
      const Eigen::Vector2d a = path[k] - path[k - 1], b = path[k + 1] - path[k];
      turning += a.x() * b.y() - a.y() * b.x();
    }
    EXPECT_LT(turning, 0) << presetName(preset);
    // From the camera's side the front of a counter-clockwise orbit runs
    // left to right.
    EXPECT_GT(path.back().x(), path.front().x()) << presetName(preset);
    const Eigen::AlignedBox2d pan = renderer.panImageBounds();
    EXPECT_GT(path[path.size() / 2].y(), pan.max().y()) << presetName(preset);
    for (const Eigen::Vector2d& p : path) {
      EXPECT_GE(p.x(), 0);
      EXPECT_LT(p.x(), rc.width);
      EXPECT_GE(p.y(), 0);
      EXPECT_LT(p.y(), rc.height) << presetName(preset);
    }
  }
  sim::SimConfig still = sim;
  still.pan.frequency = 0;
  Renderer renderer(configFor(CameraPreset::Oblique), still, sharedContext());
  EXPECT_TRUE(renderer.orbitArrowPath(0.5).empty());
}

}  // namespace
}  // namespace panflow::render

namespace panflow::render {
namespace {

// A bed of `layers` square layers of touching spheres on the bottom, out to
// R - sigma, at the pan's pose at `time`.
sim::Frame layeredBed(const Renderer& r, const sim::SimConfig& sim, double time, int layers) {
  const double sigma = sim.material.sigma, reach = sim.pan.radius - sigma;
  const sim::PanPose pose = r.kinematics().pose(time);
  sim::Frame f;
  f.time = time;
  for (int layer = 0; layer < layers; ++layer)
    for (double x = -reach; x <= reach; x += sigma)
      for (double y = -reach; y <= reach; y += sigma)
        if (std::hypot(x, y) <= reach)
          f.position.push_back(r.kinematics().toLab(pose, Vec3(x, y, (0.5 + layer) * sigma)));
  return f;
}

}  // namespace

// The margins of the frame (where the movie puts its text panel, colour bar
// and inset) show the background only, for every camera and pan phase, and
// the pan's picture lies inside the rest.
TEST(Renderer, FrameMarginsShowOnlyTheBackground) {
  sim::SimConfig sim;
  for (CameraPreset preset : kAllPresets) {
    SCOPED_TRACE(presetName(preset));
    RenderConfig rc = configFor(preset);
    rc.margins = kMargins;
    Renderer r(rc, sim, sharedContext());
    const Eigen::AlignedBox2d picture = r.pictureBounds();
    EXPECT_EQ(picture.min(), Eigen::Vector2d(150, 90));
    EXPECT_EQ(picture.max(), Eigen::Vector2d(960 - 120, 540 - 20));
    if (preset != CameraPreset::Free) {
      const Eigen::AlignedBox2d pan = r.panImageBounds();
      EXPECT_TRUE(picture.contains(pan)) << pan.min().transpose() << " / " << pan.max().transpose();
    }
    for (double t : {0.0, kTime, 0.027}) {
      const sim::Frame bed = layeredBed(r, sim, t, 3);
      const Image image = r.render(bed, std::vector<Rgba>(bed.position.size(), {220, 60, 40, 255}));
      maybeWrite(std::string("margins_") + presetName(preset) + ".png", image);
      long foreign = 0, inside = 0;
      for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
          const bool margin = x < kMargins.left || x >= image.width - kMargins.right ||
                              y < kMargins.top || y >= image.height - kMargins.bottom;
          const bool background = colourDistance(image.at(x, y), r.backgroundAt(y)) <= 2;
          if (margin && !background) ++foreign;
          if (!margin && !background) ++inside;
        }
      EXPECT_EQ(foreign, 0) << "t = " << t;
      EXPECT_GT(inside, 20000) << "t = " << t;  // the bed is in the picture
    }
  }
}

// Margins that leave no picture are an input error.
TEST(Renderer, MarginsMustLeaveAPicture) {
  sim::SimConfig sim;
  RenderConfig rc = configFor(CameraPreset::Oblique, 200, 100);
  rc.margins = {100, 0, 90, 0};
  EXPECT_THROW(Renderer(rc, sim, sharedContext()), InputError);
  rc.margins = {-1, 0, 0, 0};
  EXPECT_THROW(Renderer(rc, sim, sharedContext()), InputError);
}

// Arrows in the scene drawn just above the bottom layer show over the
// bottom layer's spheres and are hidden where a sphere of the layer above
// covers them.
TEST(Renderer, SceneArrowsPassBehindTheUpperLayer) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  for (CameraPreset preset : {CameraPreset::Top, CameraPreset::Oblique}) {
    SCOPED_TRACE(presetName(preset));
    Renderer r(configFor(preset), sim, sharedContext());
    const sim::PanPose pose = r.kinematics().pose(kTime);
    auto lab = [&](double x, double y, double z) {
      return r.kinematics().toLab(pose, Vec3(x * sigma, y * sigma, z * sigma));
    };
    sim::Frame f;
    f.time = kTime;
    // Bottom layer along the arrow's line, from x = -4 to 4 sigma; one sphere
    // above it (resting on the two under x = 0.5) and one bottom sphere apart.
    for (int k = -4; k <= 4; ++k) f.position.push_back(lab(k, 0, 0.5));
    f.position.push_back(lab(0.5, 0, 1.37));
    const Vec3 upper = f.position.back();
    f.position.push_back(lab(0, 5, 0.5));
    const std::vector<Rgba> colours(f.position.size(), {60, 90, 200, 255});
    // Along y = 0 at the top of the bottom layer, from x = -3.5 to 3.5 sigma.
    const std::vector<SceneArrow> arrows = {{lab(-3.5, 0, 1), lab(3.5, 0, 1)}};
    const Image without = r.render(f, colours);
    const Image with = r.render(f, colours, arrows);
    maybeWrite(std::string("arrows_") + presetName(preset) + ".png", with);
    // Hidden under the upper sphere: no pixel inside its silhouette (less a
    // pixel and a half at the edge) changes, though the arrow's line crosses it.
    const Eigen::Vector2d c = r.project(upper, kTime);
    const double radius = r.projectedRadius(upper, r.particleRadius(), kTime);
    ASSERT_GT(radius, 5);
    const Eigen::Vector2d a0 = r.project(arrows[0].tail, kTime),
                          a1 = r.project(arrows[0].tip, kTime);
    const Eigen::Vector2d along = (a1 - a0).normalized();
    const Eigen::Vector2d offset = (c - a0) - (c - a0).dot(along) * along;
    ASSERT_LT(offset.norm(), radius - 3) << "the arrow does not pass under the sphere";
    long changed_under = 0, under = 0;
    for (int y = int(c.y() - radius); y <= int(c.y() + radius); ++y)
      for (int x = int(c.x() - radius); x <= int(c.x() + radius); ++x)
        if (std::hypot(x + 0.5 - c.x(), y + 0.5 - c.y()) < radius - 1.5) {
          ++under;
          if (!(with.at(x, y) == without.at(x, y))) ++changed_under;
        }
    EXPECT_GT(under, 50);
    EXPECT_EQ(changed_under, 0);
    // Drawn (white) over the bottom layer elsewhere along it.
    for (double x : {-2.5, -1.5, 2.0, 3.0}) {
      const Eigen::Vector2d p = r.project(lab(x, 0, 1), kTime);
      int whitest = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Rgba px = with.at(int(p.x()) + dx, int(p.y()) + dy);
          whitest = std::max(whitest, std::min({int(px.r), int(px.g), int(px.b)}));
        }
      EXPECT_GT(whitest, 200) << "x = " << x;
    }
  }
}

// Seen from above, a sphere under four nearer ones that cover it whole is
// left out of the draw and the frame is the same; one that shows by a few
// pixels beside them is drawn, and the frame shows it.
TEST(Renderer, SpheresNoPixelShowsAreLeftOut) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  Renderer r(configFor(CameraPreset::Top), sim, sharedContext());
  const sim::PanPose pose = r.kinematics().pose(kTime);
  auto lab = [&](double x, double y, double z) {
    return r.kinematics().toLab(pose, Vec3(x * sigma, y * sigma, z * sigma));
  };
  ASSERT_GT(r.projectedRadius(lab(0, 0, 0.5), r.particleRadius(), kTime), 8);
  sim::Frame upper;
  upper.time = kTime;
  for (double x : {-0.3, 0.3})
    for (double y : {-0.3, 0.3}) upper.position.push_back(lab(x, y, 1.5));
  const Image only_upper = r.render(upper, {});
  EXPECT_EQ(r.spheresDrawn(), 4u);
  for (double x : {0.0, 0.45}) {
    SCOPED_TRACE(x);
    sim::Frame f = upper;
    f.position.insert(f.position.begin(), lab(x, 0, 0.5));  // first: drawn first if drawn
    const Image image = r.render(f, {});
    long changed = 0;
    for (int y = 0; y < image.height; ++y)
      for (int px = 0; px < image.width; ++px)
        changed += !(image.at(px, y) == only_upper.at(px, y));
    if (x == 0.0) {
      EXPECT_EQ(r.spheresDrawn(), 4u);
      EXPECT_EQ(changed, 0);
    } else {
      EXPECT_EQ(r.spheresDrawn(), 5u);
      EXPECT_GT(changed, 10);
    }
  }
}

// Spheres under a pixel and a half across have no pixel of coverage 1, so
// however many of them lie in front, a sphere behind them shows through and
// is drawn: nine tiny spheres centred on a 3x3 block of pixel centres, a
// tenth behind the middle one.
TEST(Renderer, TinySpheresInFrontHideNothing) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  const double r_px_540 = [&] {
    Renderer probe(configFor(CameraPreset::Top), sim, sharedContext());
    return probe.projectedRadius(probe.kinematics().pose(kTime).centre, probe.particleRadius(),
                                 kTime);
  }();
  const int h = std::max(16, int(std::lround(540 * 0.4 / r_px_540)));
  Renderer r(configFor(CameraPreset::Top, std::max(16, h * 16 / 9), h), sim, sharedContext());
  const Vec3 C = r.kinematics().pose(kTime).centre;
  const double r_px = r.projectedRadius(C, r.particleRadius(), kTime);
  ASSERT_GT(r_px, 0.2);
  ASSERT_LT(r_px, 0.6);
  // The top camera: image x along lab x, image y down along lab -y.
  const double metres_per_px = r.particleRadius() / r_px;
  const Eigen::Vector2d p = r.project(C, kTime);
  auto lab = [&](int dx, int dy, double z) {
    const double x = std::floor(p.x()) + 0.5 + dx, y = std::floor(p.y()) + 0.5 + dy;
    return Vec3(C.x() + (x - p.x()) * metres_per_px, C.y() - (y - p.y()) * metres_per_px,
                C.z() + z * sigma);
  };
  sim::Frame front;
  front.time = kTime;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) front.position.push_back(lab(dx, dy, 3));
  std::vector<Rgba> colours(front.position.size(), Rgba{40, 40, 40, 255});
  const Image only_front = r.render(front, colours);
  EXPECT_EQ(r.spheresDrawn(), 9u);
  sim::Frame both = front;
  both.position.push_back(lab(0, 0, 1));
  colours.push_back(Rgba{250, 250, 40, 255});
  const Image image = r.render(both, colours);
  EXPECT_EQ(r.spheresDrawn(), 10u);
  const Eigen::Vector2d mid = r.project(both.position.back(), kTime);
  EXPECT_FALSE(image.at(int(mid.x()), int(mid.y())) == only_front.at(int(mid.x()), int(mid.y())));
}

// Under whole bands of opaque sphere interiors the pan bottom is left out of
// the draw (its scissor): everywhere else it must still be drawn. Were it
// missing, the background would show through: no patch of 3 x 3 pixels
// that shows the bottom in the empty pan may show the background's colour
// (that of its row at the frame's left edge) with the spheres, whatever
// their colour (a highlight on a sphere, near-white like the top of the
// background, is a pixel or two). The spheres: a block of overlapping ones
// that covers whole bands, in the bare pan.
TEST(Renderer, PanBottomLeftOutOnlyWhereSpheresCoverIt) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  for (CameraPreset preset : {CameraPreset::Top, CameraPreset::Oblique})
    for (int samples : {1, 4}) {
      SCOPED_TRACE(std::string(presetName(preset)) + ", samples " + std::to_string(samples));
      RenderConfig rc = sampledConfigFor(preset, samples);
      Renderer r(rc, sim, sharedContext());
      sim::Frame f;
      f.time = kTime;
      const Image empty = r.render(f, {});
      const sim::PanPose pose = r.kinematics().pose(kTime);
      for (int i = -10; i <= 10; ++i)
        for (int j = -10; j <= 10; ++j)
          f.position.push_back(
              r.kinematics().toLab(pose, Vec3(0.5 * i * sigma, 0.5 * j * sigma, 0.5 * sigma)));
      const Image red = r.render(f, std::vector<Rgba>(f.position.size(), Rgba{220, 30, 30, 255}));
      const Image blue = r.render(f, std::vector<Rgba>(f.position.size(), Rgba{30, 60, 220, 255}));
      const int w = red.width, h = red.height;
      std::vector<char> shows_background(std::size_t(w) * h, 0);
      int rows_covered = 0;  // rows with 128 pixels in a row that the spheres change
      for (int y = 0; y < h; ++y) {
        const Rgba background = empty.at(0, y);
        int covered_run = 0, widest = 0;
        for (int x = 0; x < w; ++x) {
          const bool changed = !(red.at(x, y) == blue.at(x, y));
          covered_run = changed ? covered_run + 1 : 0;
          widest = std::max(widest, covered_run);
          shows_background[std::size_t(y) * w + x] =
              colourDistance(empty.at(x, y), background) > 2 && !changed &&
              colourDistance(red.at(x, y), background) <= 2;
        }
        rows_covered += widest >= 128;
      }
      int patches = 0;
      for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
          bool all = true;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              all = all && shows_background[std::size_t(y + dy) * w + (x + dx)];
          patches += all;
        }
      EXPECT_EQ(patches, 0);
      EXPECT_GT(rows_covered, 64);  // more than a band
    }
}

// A scene arrow seen from above over the empty pan: a white shaft with a
// dark outline on either side, a white head about 2 x 0.4 x 9 px wide at its
// base, narrowing to the tip; where a later arrow crosses an earlier one its
// outline is drawn over the earlier one's white shaft. (Diagonal arrows:
// their pixels' centres sample every distance from the line.)
TEST(Renderer, SceneArrowShaftHeadAndOutline) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  Renderer r(configFor(CameraPreset::Top), sim, sharedContext());
  const sim::PanPose pose = r.kinematics().pose(kTime);
  auto lab = [&](double x, double y) {
    return r.kinematics().toLab(pose, Vec3(x * sigma, y * sigma, 0.5 * sigma));
  };
  sim::Frame f;
  f.time = kTime;
  const SceneArrow first{lab(-5, -3), lab(4, 3)}, second{lab(-3, 3), lab(3, -3)};
  const Image empty = r.render(f, {});
  const Image one = r.render(f, {}, {first});
  const Image crossing = r.render(f, {}, {first, second});
  maybeWrite("arrow_top.png", one);
  maybeWrite("arrows_crossing_top.png", crossing);
  // A pixel centre's distance along the arrow from its tail and off its line [px].
  struct Place {
    double along, off;
  };
  auto place = [&](const SceneArrow& arrow, int x, int y) {
    const Eigen::Vector2d tail = r.project(arrow.tail, kTime), tip = r.project(arrow.tip, kTime);
    const Eigen::Vector2d d = (tip - tail).normalized(),
                          q = Eigen::Vector2d(x + 0.5, y + 0.5) - tail;
    return Place{q.dot(d), q.dot(Eigen::Vector2d(-d.y(), d.x()))};
  };
  auto brightness = [](Rgba c) { return std::min({int(c.r), int(c.g), int(c.b)}); };
  // Over the pixels where `where(x, y)`: the least and the largest brightness,
  // the largest darkening and colour distance against the empty pan.
  struct Extremes {
    int darkest = 255, brightest = 0, darkened = 0, changed = 0, pixels = 0;
  };
  auto extremes = [&](const Image& image, auto where) {
    Extremes e;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        if (!where(x, y)) continue;
        const Rgba c = image.at(x, y), e0 = empty.at(x, y);
        e.darkest = std::min(e.darkest, brightness(c));
        e.brightest = std::max(e.brightest, brightness(c));
        e.darkened = std::max(e.darkened, brightness(e0) - brightness(c));
        e.changed = std::max(e.changed, colourDistance(c, e0));
        ++e.pixels;
      }
    return e;
  };
  const double length = (r.project(first.tip, kTime) - r.project(first.tail, kTime)).norm();
  ASSERT_GT(length, 100);
  auto on = [&](const SceneArrow& arrow, double along0, double along1, double off0, double off1) {
    return [&, along0, along1, off0, off1](int x, int y) {
      const Place p = place(arrow, x, y);
      const double off = std::abs(p.off);
      return p.along >= along0 && p.along <= along1 && off >= off0 && off <= off1;
    };
  };
  // The shaft: white on its line, darkened 1.4-1.9 px beside it, the bottom
  // unchanged 3-5 px away.
  const double s0 = 0.2 * length, s1 = 0.4 * length;
  EXPECT_GT(extremes(one, on(first, s0, s1, 0, 0.4)).darkest, 230);
  const Extremes outline = extremes(one, on(first, s0, s1, 1.4, 1.9));
  EXPECT_GT(outline.pixels, 10);
  EXPECT_GT(outline.darkened, 80);
  EXPECT_EQ(extremes(one, on(first, s0, s1, 3, 5)).changed, 0);
  // The head: 9 px long; white 1.6-2.6 px off the line just past its base,
  // where the shaft's outline is; narrowed to under 2 px near the tip.
  const Extremes head = extremes(one, on(first, length - 8.5, length - 6, 1.6, 2.6));
  EXPECT_GT(head.pixels, 2);
  EXPECT_GT(head.brightest, 230);
  EXPECT_LE(extremes(one, on(first, length - 2, length - 0.5, 2.5, 4.5)).changed, 2);
  // Crossing: the second arrow's outline, 1.3-2 px off its line, lies over
  // the first one's white shaft.
  auto cross = [&](int x, int y) {
    const double off2 = std::abs(place(second, x, y).off);
    return std::abs(place(first, x, y).off) <= 0.5 && off2 >= 1.3 && off2 <= 2.0;
  };
  const Extremes under = extremes(one, cross), over = extremes(crossing, cross);
  EXPECT_GT(under.pixels, 1);
  EXPECT_GT(under.darkest, 230);
  EXPECT_LT(over.darkest, 190);
}

// The cut-away camera draws the spheres behind the section through the
// pan's axis and none in front of it; its cut passes through C, across the
// line of sight.
TEST(Renderer, CutAwayRemovesTheNearHalf) {
  sim::SimConfig sim;
  const double sigma = sim.material.sigma;
  Renderer r(configFor(CameraPreset::CutAway), sim, sharedContext());
  Renderer side(configFor(CameraPreset::Side), sim, sharedContext());
  EXPECT_FALSE(side.cutPlane(kTime).has_value());
  const std::optional<Eigen::Vector4d> cut = r.cutPlane(kTime);
  ASSERT_TRUE(cut.has_value());
  const sim::PanPose pose = r.kinematics().pose(kTime);
  EXPECT_NEAR(cut->head<3>().dot(pose.centre) + (*cut)[3], 0, 1e-12);
  EXPECT_NEAR(cut->head<3>().dot(pose.normal), 0, 1e-12);
  EXPECT_LT(cut->head<3>().dot(r.camera(kTime).eye) + (*cut)[3], 0);  // the eye is cut off
  sim::Frame f;
  f.time = kTime;
  const Rgba red{230, 30, 30, 255}, green{30, 200, 40, 255};
  std::vector<Rgba> colours;
  for (int k = -3; k <= 3; ++k)
    for (double y : {-4.0, 4.0}) {  // the near (-y) side red, the far side green, between
      const double x = (2 * k + (y < 0 ? 0.0 : 1.0)) * sigma;
      f.position.push_back(r.kinematics().toLab(pose, Vec3(x, y * sigma, 0.5 * sigma)));
      colours.push_back(y < 0 ? red : green);
    }
  for (Renderer* renderer : {&r, &side}) {
    const Image image = renderer->render(f, colours);
    maybeWrite(renderer == &r ? "cut_away.png" : "cut_away_side.png", image);
    long reds = 0, greens = 0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) {
        const Rgba p = image.at(x, y);
        if (p.r > p.g + 80 && p.r > p.b + 80) ++reds;
        if (p.g > p.r + 80 && p.g > p.b + 80) ++greens;
      }
    EXPECT_GT(greens, 300);
    if (renderer == &r)
      EXPECT_EQ(reds, 0);
    else
      EXPECT_GT(reds, 300);  // the side camera shows both
  }
}

}  // namespace panflow::render
