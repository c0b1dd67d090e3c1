#include "panflow/sim/collisions.hpp"

namespace panflow::sim {

CollisionRules CollisionRules::fromParams(const MaterialParams& m) {
  const double v0 = std::sqrt(m.gravity * m.sigma);  // M2
  return CollisionRules{m.sigma,
                        m.mass,
                        m.friction,
                        m.beta0,
                        Restitution(m.restitution, v0, m.velocity_dependent_restitution),
                        Restitution(m.bottom_restitution, v0, m.velocity_dependent_restitution),
                        m.wall_restitution,
                        m.spin};
}

bool CollisionRules::pair(const Vec3& n, PairState& s) const {
  if (!spin) {
    // Smooth spheres: only u_n' = -e u_n of M2.1; u_t and the spins are untouched.
    const double un_s = (s.v1 - s.v2).dot(n);
    if (un_s >= 0) return false;
    const Vec3 j = -0.5 * mass * (1 + particle(-un_s)) * un_s * n;
    s.v1 += j / mass;
    s.v2 -= j / mass;
    return true;
  }
  // M2.1: relative velocity of the contact points.
  const Vec3 u = s.v1 - s.v2 - 0.5 * sigma * (s.w1 + s.w2).cross(n);
  const double un_s = u.dot(n);
  if (un_s >= 0) return false;
  const Vec3 un = un_s * n;
  const Vec3 ut = u - un;
  const double e = particle(-un_s);
  const double beta = tangentialBeta(beta0, mu, e, un_s, ut.norm());
  const Vec3 j = -0.5 * mass * (1 + e) * un - (mass / 7) * (1 + beta) * ut;
  s.v1 += j / mass;
  s.v2 -= j / mass;
  const Vec3 dw = -(5 / (mass * sigma)) * n.cross(j);
  s.w1 += dw;
  s.w2 += dw;
  return true;
}

bool CollisionRules::wall(const Vec3& n_wall, const Vec3& wall_velocity, Vec3& v, Vec3& w) const {
  // M2.2: the wall has infinite mass; e is the constant wall restitution.
  if (!spin) return smoothWall(n_wall, wall_velocity, v, wall_restitution);
  const Vec3 u = v - 0.5 * sigma * w.cross(n_wall) - wall_velocity;
  const double un_s = u.dot(n_wall);
  if (un_s >= 0) return false;
  const Vec3 un = un_s * n_wall;
  const Vec3 ut = u - un;
  const double e = wall_restitution;
  const double beta = tangentialBeta(beta0, mu, e, un_s, ut.norm());
  const Vec3 j = -mass * (1 + e) * un - (2 * mass / 7) * (1 + beta) * ut;
  v += j / mass;
  w -= (5 / (mass * sigma)) * n_wall.cross(j);
  return true;
}

bool CollisionRules::bottomRule(const Vec3& n, const Vec3& bottom_velocity, Vec3& v,
                                bool elastic) const {
  // M2.3: all three components of the relative velocity scaled by e(|u|).
  const Vec3 u = v - bottom_velocity;
  const double un = u.dot(n);
  if (un >= 0) return false;
  const double e = elastic ? 1.0 : bottom(u.norm());
  v = bottom_velocity + e * (u - 2 * un * n);
  return true;
}

bool CollisionRules::elasticPair(const Vec3& n, PairState& s) const {
  const double un = (s.v1 - s.v2).dot(n);
  if (un >= 0) return false;
  s.v1 -= un * n;
  s.v2 += un * n;
  return true;
}

bool CollisionRules::smoothWall(const Vec3& n_wall, const Vec3& wall_velocity, Vec3& v, double e) {
  const double un = (v - wall_velocity).dot(n_wall);
  if (un >= 0) return false;
  v -= (1 + e) * un * n_wall;
  return true;
}

bool CollisionRules::elasticWall(const Vec3& n_wall, const Vec3& wall_velocity, Vec3& v) const {
  return smoothWall(n_wall, wall_velocity, v, 1.0);  // (1 + 1.0) un n = 2 un n exactly
}

}  // namespace panflow::sim
