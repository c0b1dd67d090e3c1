// omega_t and omega_r (docs/model.md M5) of velocity fields whose answer is
// known, and against the definition written out vector by vector.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "panflow/analysis/measures.hpp"

namespace {

using panflow::Vec3;
using panflow::analysis::circulation;
using panflow::analysis::MeasureGeometry;

MeasureGeometry ringGeometry() {
  MeasureGeometry g{};
  g.sigma = 0.01;
  g.pan_radius = 0.125;
  g.ring_radius = 0.75 * g.pan_radius;
  g.ring_height = 0.03;
  return g;
}

// Points spread over a pan-sized cylinder (never on the axis or the ring).
std::vector<Vec3> points(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> radius(0.005, 0.12), angle(0, 2 * M_PI), z(0.0, 0.08);
  std::vector<Vec3> r;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = radius(rng), phi = angle(rng);
    r.emplace_back(d * std::cos(phi), d * std::sin(phi), z(rng));
  }
  return r;
}

// The definition, one vector at a time: the tangent t = z x r/d, the offset
// a from the ring point under the particle, and v.t / d, v.(t x a/|a|) / |a|.
panflow::analysis::Circulation byDefinition(const std::vector<Vec3>& r, const std::vector<Vec3>& v,
                                            const MeasureGeometry& g) {
  panflow::analysis::Circulation c;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double d = std::hypot(r[i].x(), r[i].y());
    const Vec3 radial(r[i].x() / d, r[i].y() / d, 0);
    const Vec3 tangent = Vec3(0, 0, 1).cross(radial);
    const Vec3 a = r[i] - (Vec3(0, 0, g.ring_height) + g.ring_radius * radial);
    c.omega_t += v[i].dot(tangent) / d;
    c.omega_r += v[i].dot(tangent.cross(a.normalized())) / a.norm();
  }
  c.omega_t /= double(r.size());
  c.omega_r /= double(r.size());
  return c;
}

TEST(Circulation, RigidRotationAboutTheAxisIsOmegaT) {
  const MeasureGeometry g = ringGeometry();
  const std::vector<Vec3> r = points(500, 1);
  const double omega = 3.7;
  std::vector<Vec3> v;
  for (const Vec3& p : r) v.push_back(omega * Vec3(0, 0, 1).cross(p));
  const auto c = circulation(r, v, g);
  EXPECT_NEAR(c.omega_t, omega, 1e-12 * omega);
  EXPECT_NEAR(c.omega_r, 0, 1e-12 * omega);
}

TEST(Circulation, RotationAboutTheRingIsOmegaR) {
  // Each particle turns about the ring point under it, in its meridian
  // plane: v = omega (t x a), a from the ring to the particle.
  const MeasureGeometry g = ringGeometry();
  const std::vector<Vec3> r = points(500, 2);
  const double omega = -2.3;
  std::vector<Vec3> v;
  for (const Vec3& p : r) {
    const Vec3 radial = Vec3(p.x(), p.y(), 0).normalized();
    const Vec3 tangent = Vec3(0, 0, 1).cross(radial);
    const Vec3 a = p - (Vec3(0, 0, g.ring_height) + g.ring_radius * radial);
    v.push_back(omega * tangent.cross(a));
  }
  const auto c = circulation(r, v, g);
  EXPECT_NEAR(c.omega_r, omega, 1e-12 * std::abs(omega));
  EXPECT_NEAR(c.omega_t, 0, 1e-12 * std::abs(omega));
}

TEST(Circulation, RandomVelocitiesAgreeWithTheDefinition) {
  const MeasureGeometry g = ringGeometry();
  const std::vector<Vec3> r = points(2000, 3);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> speed(0, 0.2);
  std::vector<Vec3> v;
  for (std::size_t i = 0; i < r.size(); ++i) v.emplace_back(speed(rng), speed(rng), speed(rng));
  const auto fast = circulation(r, v, g), reference = byDefinition(r, v, g);
  // The mean of 2000 terms of size up to ~0.2 / 0.005: round-off far below.
  EXPECT_NEAR(fast.omega_t, reference.omega_t, 1e-12);
  EXPECT_NEAR(fast.omega_r, reference.omega_r, 1e-12);
  EXPECT_GT(std::abs(reference.omega_t), 1e-3);  // the comparison is not of zeros
}

TEST(Circulation, ParticlesOnTheAxisAddNothing) {
  const MeasureGeometry g = ringGeometry();
  const std::vector<Vec3> r = {Vec3(0, 0, 0.02), Vec3(0.05, 0, 0.02)};
  const std::vector<Vec3> v = {Vec3(1, 2, 3), Vec3(0, 0.1, 0)};
  const auto c = circulation(r, v, g);
  // The second particle alone: v.t / d = 0.1 / 0.05, over both particles.
  EXPECT_NEAR(c.omega_t, 0.5 * 0.1 / 0.05, 1e-12);
}

}  // namespace
