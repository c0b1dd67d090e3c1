// Small shared helpers for the engine tests (tests/sim).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "panflow/core/types.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/initial.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim::testing {

inline Vec3 randomUnit(Rng& rng) {
  for (;;) {
    const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double n2 = v.squaredNorm();
    if (n2 > 1e-4 && n2 <= 1) return v / std::sqrt(n2);
  }
}

// A random vector in the ball of radius `r`.
inline Vec3 randomInBall(Rng& rng, double r) {
  for (;;) {
    const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (v.squaredNorm() <= 1) return r * v;
  }
}

// The restitution law of model.md M2, written out independently of
// collisions.hpp: e(v) = 1 - B v^(3/4) below v0 = sqrt(g sigma), eps above.
inline double modelRestitution(double eps, double g, double sigma, double v) {
  const double v0 = std::sqrt(g * sigma);
  if (v >= v0) return eps;
  return 1 - (1 - eps) * std::pow(v / v0, 0.75);
}

// FNV-1a over raw bytes.
inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

inline std::uint64_t hashFrame(const Frame& f) {
  std::uint64_t h = fnv1a(f.position.data(), f.position.size() * sizeof(Vec3));
  h = fnv1a(f.velocity.data(), f.velocity.size() * sizeof(Vec3), h);
  h = fnv1a(f.spin.data(), f.spin.size() * sizeof(Vec3), h);
  return h;
}

inline bool bitIdentical(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// A small pan for quick engine runs: radius `radius_sigma` sigma, lid at 12 sigma.
inline SimConfig smallPan(long n, double radius_sigma) {
  SimConfig c;
  c.particles = n;
  c.pan.radius = radius_sigma * c.material.sigma;
  c.pan.lid_height = 12 * c.material.sigma;
  return c;
}

}  // namespace panflow::sim::testing
