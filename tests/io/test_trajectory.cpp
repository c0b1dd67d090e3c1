// Trajectory export helpers (io/trajectory.hpp): the frame range syntax and
// the pan mesh against M1 (docs/model.md) written out here. The files
// themselves are checked by the readers users open them with
// (tests/python/test_export.py: ASE, VTK, LAMMPS).
#include <gtest/gtest.h>

#include <cmath>

#include "panflow/core/error.hpp"
#include "panflow/io/trajectory.hpp"

using namespace panflow;
using io::parseFrameRange;

namespace {

std::vector<std::size_t> indices(const io::FrameRange& r) {
  std::vector<std::size_t> v;
  for (std::size_t i = r.start; i < r.stop; i += r.step) v.push_back(i);
  EXPECT_EQ(v.size(), r.size());
  return v;
}

}  // namespace

TEST(FrameRange, PythonSliceRules) {
  using V = std::vector<std::size_t>;
  EXPECT_EQ(indices(parseFrameRange("::3", 10, "t")), (V{0, 3, 6, 9}));
  EXPECT_EQ(indices(parseFrameRange("2:5", 10, "t")), (V{2, 3, 4}));
  EXPECT_EQ(indices(parseFrameRange("-3:", 10, "t")), (V{7, 8, 9}));
  EXPECT_EQ(indices(parseFrameRange(":-8", 10, "t")), (V{0, 1}));
  EXPECT_EQ(indices(parseFrameRange("4", 10, "t")), (V{4}));
  EXPECT_EQ(indices(parseFrameRange("-1", 10, "t")), (V{9}));
  EXPECT_EQ(indices(parseFrameRange("8:100:5", 10, "t")), (V{8}));  // clipped as in Python
  EXPECT_EQ(indices(parseFrameRange(":", 3, "t")), (V{0, 1, 2}));
}

TEST(FrameRange, BadRangesNameTheOptionAndText) {
  auto message = [](const std::string& text) {
    try {
      parseFrameRange(text, 10, "export --frames");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("5:2").find("export --frames: \"5:2\" selects no frame"), std::string::npos);
  EXPECT_NE(message("::0").find("STEP must be at least 1"), std::string::npos);
  EXPECT_NE(message("1:x").find("\"x\" is not an integer"), std::string::npos);
  EXPECT_NE(message("1:2:3:4").find("START:STOP:STEP"), std::string::npos);
  EXPECT_NE(message("10").find("frame 10 out of range (the file has 10 frames"), std::string::npos);
}

TEST(PanMesh, BottomWallAndLidFollowTheM1Pose) {
  sim::PanParams pan;
  pan.radius = 0.14;
  pan.orbit_radius = 0.006;
  pan.tilt = degToRad(1.5);
  pan.frequency = 25.5;
  pan.phase_shift = degToRad(144);
  pan.lid_height = 0.23;
  const double tau = 0.0123, wt = 2 * kPi * pan.frequency * tau, phi = wt - pan.phase_shift;
  const Vec3 c(pan.orbit_radius * std::cos(wt), pan.orbit_radius * std::sin(wt), 0);
  const Vec3 n(std::sin(pan.tilt) * std::cos(phi), std::sin(pan.tilt) * std::sin(phi),
               std::cos(pan.tilt));
  const int segments = 32;
  const io::PanMesh mesh = io::panMesh(pan, tau, segments);
  ASSERT_EQ(mesh.points.size(), 2u * segments);
  ASSERT_EQ(mesh.polygons.size(), 1u + segments + 1u);
  EXPECT_EQ(mesh.part.front(), 0);
  EXPECT_EQ(mesh.part.back(), 2);
  for (int k = 0; k < segments; ++k) {
    const Vec3 b = mesh.points[k] - c, t = mesh.points[segments + k] - c;
    EXPECT_NEAR(b.norm(), pan.radius, 1e-15);
    EXPECT_NEAR(b.dot(n), 0, 1e-15);               // bottom in the plane through C normal to n
    EXPECT_NEAR(t.dot(n), pan.lid_height, 1e-15);  // lid parallel to it, lid_height above
    EXPECT_NEAR((t - t.dot(n) * n).norm(), pan.radius,
                1e-15);  // wall: radius R about the tilted axis
  }
  pan.has_lid = false;
  EXPECT_EQ(io::panMesh(pan, tau, segments).part.back(), 1);  // no lid polygon
}
