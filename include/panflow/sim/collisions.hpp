// Collision rules (model.md M2). Pure functions of the velocities at contact:
// no engine state, so they are tested directly against conservation laws.
#pragma once

#include <cmath>

#include "panflow/core/types.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim {

// Velocity-dependent restitution e(v) = 1 - B v^(3/4) below v0 = sqrt(g sigma),
// epsilon above (M2). Constant epsilon if the model switches it off.
class Restitution {
 public:
  Restitution(double epsilon, double v0, bool velocity_dependent)
      : epsilon_(epsilon),
        v0_(v0),
        b_((1 - epsilon) * std::pow(v0, -0.75)),
        velocity_dependent_(velocity_dependent) {}
  double operator()(double speed) const {
    if (!velocity_dependent_ || speed >= v0_) return epsilon_;
    return 1 - b_ * std::pow(speed, 0.75);
  }
  double epsilon() const { return epsilon_; }

 private:
  double epsilon_, v0_, b_;
  bool velocity_dependent_;
};

// Tangential restitution beta of Walton's rule (M2.1): rolling value beta0 or
// Coulomb sliding; -1 (no tangential impulse) when there is no slip.
// `mass_ratio` is 7/2 for the sphere-sphere and sphere-wall rules alike.
inline double tangentialBeta(double beta0, double mu, double e, double un, double ut) {
  if (ut <= 0) return -1;
  const double coulomb = -1 + mu * (1 + e) * 3.5 * std::abs(un) / ut;
  return std::min(beta0, coulomb);
}

struct PairState {
  Vec3 v1, w1, v2, w2;
};

struct CollisionRules {
  double sigma, mass;
  double mu, beta0;
  Restitution particle, bottom;
  double wall_restitution;
  // false: smooth spheres (MaterialParams::spin), no tangential impulse in
  // pair() and wall(); spins are left unchanged.
  bool spin = true;

  static CollisionRules fromParams(const MaterialParams& m);

  // M2.1 Walton's rule. n = (r1 - r2)/|r1 - r2|. Returns false (no change) if
  // the pair is not approaching.
  bool pair(const Vec3& n, PairState& s) const;
  // M2.2 side wall or lid: n_wall points into the pan, wall_velocity is the
  // pan's material velocity at the contact point.
  bool wall(const Vec3& n_wall, const Vec3& wall_velocity, Vec3& v, Vec3& w) const;
  // M2.3 rough bottom: n the bottom normal, bottom_velocity at the contact point.
  // `elastic`: the TC model's elastic collision, e = 1.
  bool bottomRule(const Vec3& n, const Vec3& bottom_velocity, Vec3& v, bool elastic = false) const;
  // TC model: elastic, smooth (normal reversal, no tangential impulse).
  bool elasticPair(const Vec3& n, PairState& s) const;
  bool elasticWall(const Vec3& n_wall, const Vec3& wall_velocity, Vec3& v) const;
  // Normal restitution e only, no tangential impulse: wall() of smooth spheres
  // (spin false) and, with e = 1, elasticWall().
  static bool smoothWall(const Vec3& n_wall, const Vec3& wall_velocity, Vec3& v, double e);
};

}  // namespace panflow::sim
