// Bed statistics (heights, far-above fraction, granular temperature) on
// synthetic frames whose answer is known.
#include <gtest/gtest.h>

#include <cmath>

#include "panflow/analysis/measures.hpp"

using namespace panflow;
using namespace panflow::analysis;

namespace {

// A frame at a time when the pan rests (drive starts later), so the bottom is
// the plane of the pose at drive time 0.
struct PanAtRest {
  sim::SimConfig config;
  sim::PanKinematics kin{config.pan};
  MeasureGeometry geo = MeasureGeometry::fromConfig(config);
  PanAtRest() {}
  Vec3 at(double x, double y, double h) const {
    const sim::PanPose p = kin.pose(0.0);
    return Vec3(x, y,
                (kin.bottomOffset() + h - p.normal.x() * x - p.normal.y() * y) / p.normal.z());
  }
};

void push(sim::Frame& f, const Vec3& r, const Vec3& v) {
  f.position.push_back(r);
  f.velocity.push_back(v);
  f.spin.push_back(Vec3::Zero());
}

}  // namespace

TEST(BedStatistics, HeightsSpreadAndFarFraction) {
  PanAtRest s;
  sim::Frame f;
  const double H = s.geo.bed_depth;
  // Three particles at heights H/4, H/2, 3H (the last is "far": > 2 H).
  const double heights[] = {0.25 * H, 0.5 * H, 3 * H};
  for (int i = 0; i < 3; ++i) push(f, s.at(0.02 * i, 0.01, heights[i]), Vec3::Zero());
  const BedStatistics b = bedStatistics(f, s.geo, s.kin);
  const double mean = (0.25 + 0.5 + 3) * H / 3;
  double var = 0;
  for (double h : heights) var += (h - mean) * (h - mean);
  EXPECT_NEAR(b.com_height, mean, 1e-12);
  EXPECT_NEAR(b.height_spread, std::sqrt(var / 3), 1e-12);
  EXPECT_DOUBLE_EQ(b.far_fraction, 1.0 / 3);
}

TEST(BedStatistics, CollectiveMotionIsNotTemperature) {
  PanAtRest s;
  sim::Frame f;
  // Every particle moving with the same velocity (a rigid translation): T = 0.
  for (int i = 0; i < 50; ++i)
    push(f, s.at(0.003 * (i % 10), 0.003 * (i / 10), 0.006), Vec3(0.3, -0.2, 0.1));
  EXPECT_NEAR(bedStatistics(f, s.geo, s.kin).granular_temperature, 0.0, 1e-15);
}

TEST(BedStatistics, OpposedPairsGiveTheirFluctuation) {
  PanAtRest s;
  const double sigma = s.config.material.sigma;
  sim::Frame f;
  // Pairs sharing a 2-sigma cube (both at the centre of a cube) moving with
  // +-w plus a common drift: the fluctuation about the cube mean is w, so
  // T = |w|^2 / 3.
  const Vec3 w(0.1, 0.05, -0.2), drift(1, 2, 3);
  for (int k = 0; k < 4; ++k) {
    const Vec3 centre((2 * k + 1) * sigma, sigma, 5 * sigma);
    push(f, centre, drift + w);
    push(f, centre + Vec3(0.1 * sigma, 0, 0), drift - w);
  }
  // A lone particle in its own cube with a large velocity is left out.
  push(f, Vec3(-7 * sigma, -7 * sigma, 9 * sigma), Vec3(10, 10, 10));
  EXPECT_NEAR(bedStatistics(f, s.geo, s.kin).granular_temperature, w.squaredNorm() / 3, 1e-12);
}

TEST(RadialZones, MeanRadialVelocityPerThirdAndRing) {
  PanAtRest s;
  const double R = s.geo.pan_radius, sigma = s.geo.sigma;
  const double bottom = s.geo.ring_height - 0.75 * s.geo.bed_depth;
  std::vector<Vec3> position, velocity;
  // 4 particles per zone: heights 1, 2, 3 sigma (lower, middle, upper third);
  // inner at 0.3 R, outer at 0.9 R, spread round the axis; radial speed
  // 0.01 * (1 + layer) * (ring ? -1 : 1) plus a tangential part that must not count.
  for (int layer = 0; layer < 3; ++layer)
    for (int ring = 0; ring < 2; ++ring)
      for (int j = 0; j < 4; ++j) {
        const double angle = 1.5 * j + 0.3 * layer, d = (ring ? 0.9 : 0.3) * R;
        const Vec3 radial(std::cos(angle), std::sin(angle), 0), tangent(-radial.y(), radial.x(), 0);
        position.push_back(d * radial + Vec3(0, 0, bottom + (1 + layer) * sigma));
        velocity.push_back(0.01 * (1 + layer) * (ring ? -1 : 1) * radial + 0.5 * tangent);
      }
  const RadialZones z = radialZones(position, velocity, s.geo);
  for (int layer = 0; layer < 3; ++layer)
    for (int ring = 0; ring < 2; ++ring)
      EXPECT_NEAR(z.v[layer][ring], 0.01 * (1 + layer) * (ring ? -1 : 1), 1e-12)
          << "layer " << layer << " ring " << ring;
}
