// Collision rules (model.md M2; src/sim/collisions.cpp): conservation laws and
// the normal/tangential laws of Walton's rule on many random collisions, and
// the wall (M2.2) and bottom (M2.3) rules against hand-computed cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "helpers.hpp"
#include "panflow/sim/collisions.hpp"
#include "panflow/sim/initial.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim {
namespace {

using testing::modelRestitution;
using testing::randomInBall;
using testing::randomUnit;

constexpr int kRandomCollisions = 20000;

struct Kinetic {
  double m, inertia;
  double operator()(const PairState& s) const {
    return 0.5 * m * (s.v1.squaredNorm() + s.v2.squaredNorm()) +
           0.5 * inertia * (s.w1.squaredNorm() + s.w2.squaredNorm());
  }
};

// ------------------------------------------------------------ restitution

TEST(Restitution, BothBranchesAndContinuityAtV0) {
  const MaterialParams m;
  const double v0 = std::sqrt(m.gravity * m.sigma);
  const Restitution e(0.6, v0, true);
  // Above v0: the constant.
  EXPECT_DOUBLE_EQ(e(v0), 0.6);
  EXPECT_DOUBLE_EQ(e(2 * v0), 0.6);
  EXPECT_DOUBLE_EQ(e(100.0), 0.6);
  // Below: 1 - B v^(3/4), B = (1 - eps) v0^(-3/4); by hand at v0/16: (1/16)^(3/4) = 1/8.
  EXPECT_NEAR(e(v0 / 16), 1 - 0.4 / 8, 1e-14);
  EXPECT_NEAR(e(v0 / 2), 1 - 0.4 * std::pow(0.5, 0.75), 1e-14);
  // Continuity at v0 and the limit e -> 1 at rest.
  EXPECT_NEAR(e(v0 * (1 - 1e-12)), 0.6, 1e-11);
  EXPECT_NEAR(e(1e-12), 1.0, 1e-8);
  EXPECT_DOUBLE_EQ(e(0.0), 1.0);
  // Monotone decreasing below v0.
  double prev = e(0.0);
  for (int k = 1; k <= 1000; ++k) {
    const double x = e(v0 * k / 1000.0);
    EXPECT_LE(x, prev);
    prev = x;
  }
  // Switched off: the constant everywhere.
  const Restitution c(0.6, v0, false);
  EXPECT_DOUBLE_EQ(c(1e-6), 0.6);
  EXPECT_DOUBLE_EQ(c(v0 / 2), 0.6);
}

TEST(Restitution, FromParamsUsesSqrtGSigma) {
  MaterialParams m;
  m.gravity = 4.0;
  m.sigma = 0.01;  // v0 = 0.2 m/s
  const CollisionRules r = CollisionRules::fromParams(m);
  EXPECT_DOUBLE_EQ(r.particle(0.2), m.restitution);
  EXPECT_DOUBLE_EQ(r.bottom(0.2), m.bottom_restitution);
  EXPECT_NEAR(r.particle(0.2 / 16), 1 - (1 - m.restitution) / 8, 1e-14);
  EXPECT_NEAR(r.bottom(0.2 / 16), 1 - (1 - m.bottom_restitution) / 8, 1e-14);
  EXPECT_GT(r.particle(0.199), m.restitution);
}

// ----------------------------------------------------------- pair (M2.1)

struct PairStats {
  int sliding = 0, sticking = 0, fast = 0, slow = 0;
};

// Random approaching pairs: checks every M2.1 property of one collision.
void checkRandomPairs(const MaterialParams& mat, std::uint64_t seed, PairStats& stats) {
  const CollisionRules rules = CollisionRules::fromParams(mat);
  const double sigma = mat.sigma, m = mat.mass, inertia = m * sigma * sigma / 10;
  const Kinetic kinetic{m, inertia};
  Rng rng(seed);
  for (int k = 0; k < kRandomCollisions; ++k) {
    Vec3 n = randomUnit(rng);
    // Speeds from well below to well above v0 = 0.34 m/s; spins ~ v/sigma.
    const double vs = std::pow(10.0, rng.uniform(-3, 0.5));
    PairState s{randomInBall(rng, vs), randomInBall(rng, vs / sigma), randomInBall(rng, vs),
                randomInBall(rng, vs / sigma)};
    if ((s.v1 - s.v2).dot(n) >= 0) n = -n;  // approaching (spin does not enter u.n)
    const Vec3 r1 = randomInBall(rng, 0.2);
    const Vec3 r2 = r1 - sigma * n;
    const Vec3 p = randomInBall(rng, 1.0);  // reference point for angular momentum
    const PairState s0 = s;

    const Vec3 u = s.v1 - s.v2 - 0.5 * sigma * (s.w1 + s.w2).cross(n);
    const double un = u.dot(n);
    const Vec3 ut = u - un * n;
    ASSERT_LT(un, 0);
    ASSERT_TRUE(rules.pair(n, s));

    // Linear momentum.
    const Vec3 dp = (s.v1 + s.v2) - (s0.v1 + s0.v2);
    EXPECT_LE(dp.norm(), 1e-13 * (s0.v1.norm() + s0.v2.norm())) << "collision " << k;
    // Angular momentum about p: m (r - p) x v + I w.
    auto angular = [&](const PairState& q) {
      return Vec3(m * (r1 - p).cross(q.v1) + m * (r2 - p).cross(q.v2) + inertia * (q.w1 + q.w2));
    };
    const double scale = m * ((r1 - p).norm() * s0.v1.norm() + (r2 - p).norm() * s0.v2.norm()) +
                         inertia * (s0.w1.norm() + s0.w2.norm());
    EXPECT_LE((angular(s) - angular(s0)).norm(), 1e-12 * scale) << "collision " << k;
    // Energy never increases.
    const double e0 = kinetic(s0), e1 = kinetic(s);
    EXPECT_LE(e1, e0 * (1 + 1e-13)) << "collision " << k;

    // Normal law u_n' = -e(|u_n|) u_n.
    const double e = modelRestitution(mat.restitution, mat.gravity, sigma, -un);
    (-un >= std::sqrt(mat.gravity * sigma) ? stats.fast : stats.slow)++;
    const Vec3 u1 = s.v1 - s.v2 - 0.5 * sigma * (s.w1 + s.w2).cross(n);
    EXPECT_NEAR(u1.dot(n), -e * un, 1e-12 * u.norm()) << "collision " << k;
    // Tangential law u_t' = -beta u_t, beta = min(beta0, -1 + mu (1+e)(7/2)|u_n|/|u_t|).
    const Vec3 ut1 = u1 - u1.dot(n) * n;
    const double coulomb = -1 + mat.friction * (1 + e) * 3.5 * (-un) / ut.norm();
    const double beta = std::min(mat.beta0, coulomb);
    EXPECT_LE((ut1 + beta * ut).norm(), 1e-11 * u.norm()) << "collision " << k;
    // Impulse on particle 1 and the Coulomb bound.
    const Vec3 j = m * (s.v1 - s0.v1);
    const double jn = std::abs(j.dot(n)), jt = (j - j.dot(n) * n).norm();
    EXPECT_NEAR(jn, 0.5 * m * (1 + e) * (-un), 1e-12 * m * u.norm() + 1e-14 * m * vs);
    if (coulomb < mat.beta0) {
      ++stats.sliding;
      // (j is m times a velocity difference: absolute round-off ~ m eps |v|)
      EXPECT_NEAR(jt, mat.friction * jn, 1e-11 * jn + 1e-14 * m * vs) << "sliding, collision " << k;
    } else {
      ++stats.sticking;
      EXPECT_LT(jt, mat.friction * jn * (1 + 1e-12)) << "sticking, collision " << k;
      EXPECT_LE((ut1 + mat.beta0 * ut).norm(), 1e-11 * u.norm());
    }
    // Both spins change by the same amount -(5/(m sigma)) n x J.
    const Vec3 dw = -(5 / (m * sigma)) * n.cross(j);
    EXPECT_LE((s.w1 - s0.w1 - dw).norm(), 1e-10 * (dw.norm() + vs / sigma));
    EXPECT_LE((s.w2 - s0.w2 - dw).norm(), 1e-10 * (dw.norm() + vs / sigma));
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(PairRule, ConservationAndWaltonLawsOnRandomCollisions) {
  PairStats stats;
  checkRandomPairs(MaterialParams{}, 11, stats);
  // Both branches of e(v) and of beta must have been exercised.
  EXPECT_GT(stats.sliding, kRandomCollisions / 20);
  EXPECT_GT(stats.sticking, kRandomCollisions / 20);
  EXPECT_GT(stats.fast, kRandomCollisions / 20);
  EXPECT_GT(stats.slow, kRandomCollisions / 20);
}

TEST(PairRule, OtherMaterials) {
  MaterialParams m;
  m.restitution = 0.9;
  m.friction = 0.1;
  m.beta0 = -0.2;
  PairStats stats;
  checkRandomPairs(m, 12, stats);
  EXPECT_GT(stats.sliding, 100);
  EXPECT_GT(stats.sticking, 100);
  m = MaterialParams{};
  m.velocity_dependent_restitution = false;  // constant e: the normal law uses eps
  const CollisionRules rules = CollisionRules::fromParams(m);
  const Vec3 n(0, 0, 1);
  PairState s{Vec3(0, 0, -0.01), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  ASSERT_TRUE(rules.pair(n, s));
  EXPECT_NEAR((s.v1 - s.v2).z(), 0.6 * 0.01, 1e-15);
}

TEST(PairRule, ContinuousAcrossV0) {
  const MaterialParams mat;
  const CollisionRules rules = CollisionRules::fromParams(mat);
  const double v0 = std::sqrt(mat.gravity * mat.sigma);
  const Vec3 n(1, 0, 0);
  auto after = [&](double speed) {
    PairState s{Vec3(-speed, 0, 0), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    EXPECT_TRUE(rules.pair(n, s));
    return (s.v1 - s.v2).x() / speed;  // = e
  };
  EXPECT_NEAR(after(v0 * (1 - 1e-10)), 0.6, 1e-9);
  EXPECT_NEAR(after(v0), 0.6, 1e-14);
  EXPECT_NEAR(after(v0 * 1.5), 0.6, 1e-14);
  EXPECT_NEAR(after(v0 / 16), 1 - 0.4 / 8, 1e-13);
}

TEST(PairRule, HandComputedStickingAndSlidingHits) {
  // Head-on approach 1 m/s along n = x with 1 m/s slip along y, no spin:
  // u_n = 1, u_t = 1, e = eps = 0.6; Coulomb beta = -1 + 0.5*1.6*3.5 = 1.8 > beta0,
  // so it sticks: beta = 0.35. J = -(m/2)(1.6)(-1,0,0) - (m/7)(1.35)(0,1,0).
  const MaterialParams mat;
  const CollisionRules rules = CollisionRules::fromParams(mat);
  const Vec3 n(1, 0, 0);
  PairState s{Vec3(-0.5, 0.5, 0), Vec3::Zero(), Vec3(0.5, -0.5, 0), Vec3::Zero()};
  ASSERT_TRUE(rules.pair(n, s));
  EXPECT_NEAR(s.v1.x(), -0.5 + 0.8, 1e-15);
  EXPECT_NEAR(s.v1.y(), 0.5 - 1.35 / 7, 1e-15);
  EXPECT_NEAR(s.v2.x(), 0.5 - 0.8, 1e-15);
  EXPECT_NEAR(s.v2.y(), -0.5 + 1.35 / 7, 1e-15);
  // dw = -(5/(m sigma)) n x J, n x J = (0, 0, -m 1.35/7).
  EXPECT_NEAR(s.w1.z(), 5 * 1.35 / 7 / mat.sigma, 1e-12);
  EXPECT_NEAR(s.w2.z(), 5 * 1.35 / 7 / mat.sigma, 1e-12);
  // Slip 10 m/s against approach 0.1 m/s (< v0: e = 1 - 0.4 (0.1/v0)^(3/4)):
  // sliding, |J_t| = mu |J_n|.
  const double e = 1 - 0.4 * std::pow(0.1 / std::sqrt(9.81 * 0.0115), 0.75);
  PairState q{Vec3(-0.1, 10, 0), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  ASSERT_TRUE(rules.pair(n, q));
  EXPECT_NEAR(q.v1.x(), -0.1 + 0.5 * (1 + e) * 0.1, 1e-15);
  EXPECT_NEAR(q.v1.y(), 10 - 0.5 * 0.5 * (1 + e) * 0.1, 1e-13);
}

TEST(PairRule, SeparatingPairIsUnchanged) {
  const CollisionRules rules = CollisionRules::fromParams(MaterialParams{});
  const Vec3 n(0, 0, 1);
  PairState s{Vec3(0, 1, 0.1), Vec3(1, 2, 3), Vec3(0, -1, 0), Vec3(-3, 2, 1)};
  const PairState s0 = s;
  EXPECT_FALSE(rules.pair(n, s));
  EXPECT_EQ(s.v1, s0.v1);
  EXPECT_EQ(s.v2, s0.v2);
  EXPECT_EQ(s.w1, s0.w1);
  EXPECT_EQ(s.w2, s0.w2);
  EXPECT_FALSE(rules.elasticPair(n, s));
}

TEST(PairRule, ElasticSmoothVariantConservesEnergyAndMomentum) {
  const MaterialParams mat;
  const CollisionRules rules = CollisionRules::fromParams(mat);
  Rng rng(13);
  for (int k = 0; k < kRandomCollisions; ++k) {
    Vec3 n = randomUnit(rng);
    PairState s{randomInBall(rng, 2), randomInBall(rng, 100), randomInBall(rng, 2),
                randomInBall(rng, 100)};
    if ((s.v1 - s.v2).dot(n) >= 0) n = -n;
    const PairState s0 = s;
    ASSERT_TRUE(rules.elasticPair(n, s));
    const double k0 = s0.v1.squaredNorm() + s0.v2.squaredNorm();
    EXPECT_NEAR(s.v1.squaredNorm() + s.v2.squaredNorm(), k0, 1e-13 * k0);
    EXPECT_LE((s.v1 + s.v2 - s0.v1 - s0.v2).norm(), 1e-14 * std::sqrt(k0));
    EXPECT_NEAR((s.v1 - s.v2).dot(n), -(s0.v1 - s0.v2).dot(n), 1e-14 * std::sqrt(k0));
    EXPECT_EQ(s.w1, s0.w1);  // smooth: spins untouched
    EXPECT_EQ(s.w2, s0.w2);
  }
}

// ----------------------------------------------------------- wall (M2.2)

TEST(WallRule, HeadOnHitOnMovingWall) {
  // Wall at +x (inward normal -x) moving at -0.2 m/s towards the particle,
  // particle at +1 m/s, no spin. e = 1: relative 1.2 reversed: v' = -0.2 - 1.2.
  const CollisionRules rules = CollisionRules::fromParams(MaterialParams{});
  Vec3 v(1, 0, 0), w = Vec3::Zero();
  ASSERT_TRUE(rules.wall(Vec3(-1, 0, 0), Vec3(-0.2, 0, 0), v, w));
  EXPECT_NEAR(v.x(), -1.4, 1e-15);
  EXPECT_EQ(v.y(), 0.0);
  EXPECT_EQ(v.z(), 0.0);
  EXPECT_EQ(w, Vec3::Zero());
  // Moving away from the wall faster than the wall follows: nothing happens.
  Vec3 v2(-0.1, 0, 0), w2(0, 0, 0);
  EXPECT_FALSE(rules.wall(Vec3(-1, 0, 0), Vec3(-0.05, 0, 0), v2, w2));
  EXPECT_EQ(v2, Vec3(-0.1, 0, 0));
  // The wall catches up with a particle moving away more slowly than it.
  Vec3 v3(-0.1, 0, 0), w3(0, 0, 0);
  EXPECT_TRUE(rules.wall(Vec3(-1, 0, 0), Vec3(-0.3, 0, 0), v3, w3));
  EXPECT_NEAR(v3.x(), -0.5, 1e-15);
}

TEST(WallRule, HandComputedSlidingAndStickingHits) {
  const MaterialParams mat;
  const CollisionRules rules = CollisionRules::fromParams(mat);
  const double sigma = mat.sigma;
  const Vec3 n(1, 0, 0);  // wall at -x
  {
    // u = (-0.1, 1, 0): Coulomb beta = -1 + 0.5*2*3.5*0.1 = -0.65 < beta0: sliding.
    // J/m = (0.2, 0, 0) - (2/7)(0.35)(0, 1, 0) = (0.2, -0.1, 0).
    Vec3 v(-0.1, 1.0, 0), w = Vec3::Zero();
    ASSERT_TRUE(rules.wall(n, Vec3::Zero(), v, w));
    EXPECT_NEAR(v.x(), 0.1, 1e-15);
    EXPECT_NEAR(v.y(), 0.9, 1e-15);
    EXPECT_NEAR(v.z(), 0.0, 1e-15);
    // w' = -(5/(m sigma)) n x J = -(5/sigma) (0, 0, -0.1).
    EXPECT_NEAR(w.z(), 0.5 / sigma, 1e-12);
    EXPECT_NEAR(w.x(), 0.0, 1e-12);
    EXPECT_NEAR(w.y(), 0.0, 1e-12);
    // |J_t| = 0.1 m = mu |J_n| = 0.5 * 0.2 m; contact-point slip 1 -> 0.65.
    const Vec3 u1 = v - 0.5 * sigma * w.cross(n);
    EXPECT_NEAR(u1.y(), 0.65, 1e-14);
  }
  {
    // Same with a moving wall: wall velocity (0.05, 0.3, 0), particle (-0.05, 1.3, 0):
    // the same relative velocity, so the same impulse.
    Vec3 v(-0.05, 1.3, 0), w = Vec3::Zero();
    ASSERT_TRUE(rules.wall(n, Vec3(0.05, 0.3, 0), v, w));
    EXPECT_NEAR(v.x(), 0.15, 1e-15);
    EXPECT_NEAR(v.y(), 1.2, 1e-15);
    EXPECT_NEAR(w.z(), 0.5 / sigma, 1e-12);
  }
  {
    // u = (-1, 0.1, 0): Coulomb 34 > beta0: sticking, u_t' = -0.35 u_t.
    // J/m = (2, 0, 0) - (2/7)(1.35)(0, 0.1, 0).
    Vec3 v(-1, 0.1, 0), w = Vec3::Zero();
    ASSERT_TRUE(rules.wall(n, Vec3::Zero(), v, w));
    EXPECT_NEAR(v.x(), 1.0, 1e-15);
    EXPECT_NEAR(v.y(), 0.1 - 2.0 / 7 * 1.35 * 0.1, 1e-15);
    EXPECT_NEAR(w.z(), 5.0 / sigma * (2.0 / 7 * 1.35 * 0.1), 1e-11);
    const Vec3 u1 = v - 0.5 * sigma * w.cross(n);
    EXPECT_NEAR(u1.y(), -0.35 * 0.1, 1e-14);
  }
  {
    // Slip produced by spin alone: v = (-1, 0, 0), w = (0, 0, 20/sigma):
    // u = v - (sigma/2) w x n = (-1, 0, 0) - (0, 10, 0);
    // Coulomb -1 + 0.5*2*3.5*(1/10) = -0.65 < beta0: sliding.
    Vec3 v(-1, 0, 0), w(0, 0, 20 / sigma);
    ASSERT_TRUE(rules.wall(n, Vec3::Zero(), v, w));
    // J/m = (2, 0, 0) - (2/7)(0.35)(0, -10, 0) = (2, 1, 0).
    EXPECT_NEAR(v.x(), 1.0, 1e-14);
    EXPECT_NEAR(v.y(), 1.0, 1e-14);
    // w' = w - (5/sigma) n x (2, 1, 0) = w - (5/sigma)(0, 0, 1).
    EXPECT_NEAR(w.z() * sigma, 20 - 5, 1e-11);
  }
}

TEST(WallRule, RandomHitsObeyTheLaws) {
  const MaterialParams mat;
  const CollisionRules rules = CollisionRules::fromParams(mat);
  const double sigma = mat.sigma, m = mat.mass, inertia = m * sigma * sigma / 10;
  Rng rng(21);
  int sliding = 0, sticking = 0;
  for (int k = 0; k < kRandomCollisions; ++k) {
    const Vec3 n = randomUnit(rng);
    const double vs = std::pow(10.0, rng.uniform(-3, 0.5));
    const Vec3 vw = randomInBall(rng, 1.0);
    Vec3 v = randomInBall(rng, vs) + vw, w = randomInBall(rng, vs / sigma);
    if ((v - vw).dot(n) >= 0) v -= 2 * (v - vw).dot(n) * n;
    const Vec3 v0 = v, w0 = w;
    const Vec3 u = v - 0.5 * sigma * w.cross(n) - vw;
    const double un = u.dot(n);
    const Vec3 ut = u - un * n;
    ASSERT_TRUE(rules.wall(n, vw, v, w));
    const Vec3 u1 = v - 0.5 * sigma * w.cross(n) - vw;
    // (u is a difference of velocities up to ~1 m/s: absolute round-off ~ eps |v|)
    const double tol = 1e-12 * u.norm() + 1e-15 * (v0.norm() + vw.norm() + 0.5 * sigma * w0.norm());
    // e = 1 in the normal direction.
    EXPECT_NEAR(u1.dot(n), -un, tol);
    const double coulomb = -1 + mat.friction * 2 * 3.5 * (-un) / ut.norm();
    const double beta = std::min(mat.beta0, coulomb);
    EXPECT_LE((u1 - u1.dot(n) * n + beta * ut).norm(), 10 * tol);
    const Vec3 j = m * (v - v0);
    const double jn = std::abs(j.dot(n)), jt = (j - j.dot(n) * n).norm();
    const double round_off = 1e-14 * m * (v0.norm() + vw.norm());  // j = m (v - v0)
    if (coulomb < mat.beta0) {
      ++sliding;
      EXPECT_NEAR(jt, mat.friction * jn, 1e-11 * jn + round_off);
    } else {
      ++sticking;
      EXPECT_LT(jt, mat.friction * jn * (1 + 1e-12) + round_off);
    }
    // Angular momentum about the contact point is conserved (the impulse acts there).
    const Vec3 arm = 0.5 * sigma * n;  // centre minus contact point
    const Vec3 l0 = m * arm.cross(v0) + inertia * w0;
    const Vec3 l1 = m * arm.cross(v) + inertia * w;
    EXPECT_LE((l1 - l0).norm(), 1e-11 * (m * 0.5 * sigma * v0.norm() + inertia * w0.norm()));
    // Energy in the wall frame never increases.
    const double k0 = m * (v0 - vw).squaredNorm() + inertia * w0.squaredNorm();
    const double k1 = m * (v - vw).squaredNorm() + inertia * w.squaredNorm();
    EXPECT_LE(k1, k0 * (1 + 1e-13));
    if (HasFailure()) return;
  }
  EXPECT_GT(sliding, kRandomCollisions / 20);
  EXPECT_GT(sticking, kRandomCollisions / 20);
}

TEST(WallRule, ElasticVariantConservesEnergyInWallFrame) {
  const CollisionRules rules = CollisionRules::fromParams(MaterialParams{});
  Rng rng(22);
  for (int k = 0; k < kRandomCollisions; ++k) {
    const Vec3 n = randomUnit(rng);
    const Vec3 vw = randomInBall(rng, 1.0);
    Vec3 v = randomInBall(rng, 2.0);
    if ((v - vw).dot(n) >= 0) v -= 2 * (v - vw).dot(n) * n;
    const Vec3 v0 = v;
    ASSERT_TRUE(rules.elasticWall(n, vw, v));
    const double k0 = (v0 - vw).squaredNorm();
    EXPECT_NEAR((v - vw).squaredNorm(), k0, 1e-13 * k0 + 1e-30);
    EXPECT_NEAR((v - vw).dot(n), -(v0 - vw).dot(n), 1e-14 * (v0.norm() + vw.norm()));
    const Vec3 t0 = (v0 - vw) - (v0 - vw).dot(n) * n, t1 = (v - vw) - (v - vw).dot(n) * n;
    EXPECT_LE((t1 - t0).norm(), 1e-14 * (v0.norm() + vw.norm()));
  }
  // Receding relative to a wall that moves the same way more slowly: no change.
  Vec3 v(1, 2, 3);
  EXPECT_FALSE(rules.elasticWall(Vec3(0, 0, 1), Vec3(0, 0, 2.5), v));
  EXPECT_EQ(v, Vec3(1, 2, 3));
  // Overtaken by a faster wall: reflected in the wall frame, 3 -> 2*3.5 - 3.
  EXPECT_TRUE(rules.elasticWall(Vec3(0, 0, 1), Vec3(0, 0, 3.5), v));
  EXPECT_NEAR(v.z(), 4.0, 1e-15);
}

// --------------------------------------------------------- bottom (M2.3)

TEST(BottomRule, HandComputedHitWithTangentialSlip) {
  const MaterialParams mat;
  const CollisionRules rules = CollisionRules::fromParams(mat);
  const Vec3 n(0, 0, 1);
  {
    // Bottom velocity (0.1, 0, 0.05), particle (0.5, 0, -0.4): u = (0.4, 0, -0.45),
    // |u| = 0.602 > v0 = 0.336: e = 0.8. v' = V_b + 0.8 (0.4, 0, 0.45).
    Vec3 v(0.5, 0, -0.4);
    ASSERT_TRUE(rules.bottomRule(n, Vec3(0.1, 0, 0.05), v));
    EXPECT_NEAR(v.x(), 0.42, 1e-15);
    EXPECT_NEAR(v.y(), 0.0, 1e-15);
    EXPECT_NEAR(v.z(), 0.41, 1e-15);
  }
  {
    // Slow: u = (0.06, 0.08, -0.1) (|u| = sqrt(0.02)), e = 1 - 0.2 (|u|/v0)^(3/4).
    const double e = 1 - 0.2 * std::pow(std::sqrt(0.02) / std::sqrt(9.81 * 0.0115), 0.75);
    Vec3 v(0.06, 0.08, -0.1);
    ASSERT_TRUE(rules.bottomRule(n, Vec3::Zero(), v));
    EXPECT_NEAR(v.x(), e * 0.06, 1e-15);
    EXPECT_NEAR(v.y(), e * 0.08, 1e-15);
    EXPECT_NEAR(v.z(), e * 0.1, 1e-15);
  }
  {
    // Tilted normal n = (sin g, 0, cos g) at g = 30 deg, bottom at rest, particle
    // straight down at 1 m/s: u.n = -cos g; v' = 0.8 (u - 2 (u.n) n).
    const double s = 0.5, c = std::sqrt(3.0) / 2;
    Vec3 v(0, 0, -1);
    ASSERT_TRUE(rules.bottomRule(Vec3(s, 0, c), Vec3::Zero(), v));
    EXPECT_NEAR(v.x(), 0.8 * 2 * c * s, 1e-15);
    EXPECT_NEAR(v.z(), 0.8 * (-1 + 2 * c * c), 1e-15);
  }
  {
    // The TC model's elastic bottom: e = 1.
    Vec3 v(0.5, 0, -0.4);
    ASSERT_TRUE(rules.bottomRule(n, Vec3(0.1, 0, 0.05), v, true));
    EXPECT_NEAR(v.x(), 0.5, 1e-15);
    EXPECT_NEAR(v.z(), 0.5, 1e-15);
  }
  {
    // Moving away from the bottom (relative): unchanged.
    Vec3 v(0.5, 0, 0.04);
    EXPECT_FALSE(rules.bottomRule(n, Vec3(0, 0, 0.03), v));
    EXPECT_EQ(v, Vec3(0.5, 0, 0.04));
  }
}

TEST(BottomRule, RandomHitsScaleTheMirroredRelativeVelocity) {
  const MaterialParams mat;
  const CollisionRules rules = CollisionRules::fromParams(mat);
  Rng rng(31);
  for (int k = 0; k < kRandomCollisions; ++k) {
    const Vec3 n = randomUnit(rng);
    const Vec3 vb = randomInBall(rng, 1.0);
    Vec3 v = vb + randomInBall(rng, std::pow(10.0, rng.uniform(-3, 0.5)));
    if ((v - vb).dot(n) >= 0) v -= 2 * (v - vb).dot(n) * n;
    const Vec3 u = v - vb;
    ASSERT_TRUE(rules.bottomRule(n, vb, v));
    const Vec3 u1 = v - vb;
    const double e = modelRestitution(mat.bottom_restitution, mat.gravity, mat.sigma, u.norm());
    // (u' = v' - V_b: absolute round-off ~ eps |V_b|)
    const double tol = 1e-13 * u.norm() + 1e-15 * vb.norm();
    EXPECT_NEAR(u1.norm(), e * u.norm(), tol);
    EXPECT_NEAR(u1.dot(n), -e * u.dot(n), tol);
    const Vec3 t0 = u - u.dot(n) * n, t1 = u1 - u1.dot(n) * n;
    EXPECT_LE((t1 - e * t0).norm(), tol);
    // Elastic: energy in the bottom frame conserved.
    Vec3 ve = vb + u;
    ASSERT_TRUE(rules.bottomRule(n, vb, ve, true));
    EXPECT_NEAR((ve - vb).norm(), u.norm(), tol);
    if (HasFailure()) return;
  }
}

}  // namespace
}  // namespace panflow::sim
