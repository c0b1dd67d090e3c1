// Named approximations of the exact model (model.md M1 last paragraph;
// sim::ModelApproximations vertical_wall, small_angle_bottom; sim::MaterialParams spin): each one
// does what it says, its root searches never miss a first contact, and the engine stays valid with
// it.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "helpers.hpp"
#include "panflow/sim/boundary.hpp"
#include "panflow/sim/collisions.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::sim {
namespace {

using testing::drivenPan;
using testing::expectValidRun;
using testing::hashFrame;
using testing::makeSetup;
using testing::PanSetup;
using testing::randomInBall;
using testing::randomUnit;
using testing::scenarios;
using testing::smallPan;
using testing::stressRoots;

MaterialParams smoothSpheres() {
  MaterialParams m;
  m.spin = false;
  return m;
}
ModelApproximations verticalWall() {
  ModelApproximations a;
  a.vertical_wall = true;
  return a;
}
ModelApproximations smallAngleBottom() {
  ModelApproximations a;
  a.small_angle_bottom = true;
  return a;
}

// ------------------------------------------------ smooth spheres (spin off)

// Relative velocity of the contact points (M2.1) and its normal/tangential parts.
Vec3 contactVelocity(const PairState& s, const Vec3& n, double sigma) {
  return s.v1 - s.v2 - 0.5 * sigma * (s.w1 + s.w2).cross(n);
}

TEST(SmoothSpheres, PairKeepsTangentialVelocityAndZeroSpin) {
  const MaterialParams mat = smoothSpheres();
  const CollisionRules smooth = CollisionRules::fromParams(mat);
  const CollisionRules rough = CollisionRules::fromParams(MaterialParams{});
  Rng rng(11);
  int rough_changed = 0;
  for (int k = 0; k < 2000; ++k) {
    Vec3 n = randomUnit(rng);
    const double vs = std::pow(10.0, rng.uniform(-3, 0.5));
    PairState s{randomInBall(rng, vs), Vec3::Zero(), randomInBall(rng, vs), Vec3::Zero()};
    if ((s.v1 - s.v2).dot(n) >= 0) n = -n;
    const Vec3 u0 = contactVelocity(s, n, mat.sigma);
    const double un0 = u0.dot(n);
    const Vec3 ut0 = u0 - un0 * n;
    if (ut0.norm() < 1e-3 * vs) continue;  // oblique collisions only
    const Vec3 momentum0 = s.v1 + s.v2;

    PairState a = s;
    ASSERT_TRUE(smooth.pair(n, a));
    const Vec3 u = contactVelocity(a, n, mat.sigma);
    const double un = u.dot(n);
    EXPECT_LT((u - un * n - ut0).norm(), 1e-12 * (1 + ut0.norm())) << "u_t conserved";
    EXPECT_NEAR(un, -smooth.particle(-un0) * un0, 1e-12 * (1 + std::abs(un0))) << "u_n' = -e u_n";
    EXPECT_EQ(a.w1, Vec3::Zero());
    EXPECT_EQ(a.w2, Vec3::Zero());
    EXPECT_LT((a.v1 + a.v2 - momentum0).norm(), 1e-12 * (1 + momentum0.norm()));

    // The default rough rule changes u_t of the same collision (and spins).
    PairState b = s;
    ASSERT_TRUE(rough.pair(n, b));
    const Vec3 ub = contactVelocity(b, n, mat.sigma);
    if ((ub - ub.dot(n) * n - ut0).norm() > 1e-3 * ut0.norm() && b.w1.norm() > 0) ++rough_changed;
  }
  EXPECT_GT(rough_changed, 1000) << "the rough rule should change u_t and the spins";
}

TEST(SmoothSpheres, WallAndLidKeepTangentialVelocityAndZeroSpin) {
  const CollisionRules smooth = CollisionRules::fromParams(smoothSpheres());
  const CollisionRules rough = CollisionRules::fromParams(MaterialParams{});
  Rng rng(12);
  for (int k = 0; k < 500; ++k) {
    const Vec3 n = randomUnit(rng);
    const Vec3 vw = randomInBall(rng, 1.0);
    Vec3 v = vw + randomInBall(rng, 1.0);
    if ((v - vw).dot(n) >= 0) v -= 2 * (v - vw).dot(n) * n;
    const Vec3 u0 = v - vw;
    const Vec3 ut0 = u0 - u0.dot(n) * n;
    Vec3 w = Vec3::Zero(), vs = v;
    ASSERT_TRUE(smooth.wall(n, vw, vs, w));
    const Vec3 u = vs - vw;
    EXPECT_LT((u - u.dot(n) * n - ut0).norm(), 1e-12);
    EXPECT_NEAR(u.dot(n), -smooth.wall_restitution * u0.dot(n), 1e-12);
    EXPECT_EQ(w, Vec3::Zero());
    Vec3 wr = Vec3::Zero(), vr = v;
    ASSERT_TRUE(rough.wall(n, vw, vr, wr));
    if (ut0.norm() > 1e-2) {
      EXPECT_GT(wr.norm(), 0) << "the rough wall spins the particle";
    }
  }
}

// ------------------------------------------------------------ vertical wall

// The pan at drive time 0 (the drive starts later, so the pose is the rest
// pose, tilted): a particle moving horizontally from horizontal distance
// Rw - delta from C reaches the vertical wall after the horizontal chord,
// whatever its height; the tilted wall would be reached at another time.
TEST(VerticalWall, HorizontalFlightContactAtTheChordTime) {
  PanParams pan;
  pan.drive_start = 10;  // at rest in the drive-time-0 pose for the whole test
  pan.tilt = degToRad(1.5);
  std::unique_ptr<PanSetup> vertical(makeSetup(pan, {}, verticalWall()));
  std::unique_ptr<PanSetup> tilted(makeSetup(pan));
  const double sigma = vertical->sigma(), g = vertical->g();
  const double rw = pan.radius - 0.5 * sigma;
  const PanPose pose = vertical->kin.pose(0);
  Rng rng(21);
  double largest_difference = 0;
  for (int k = 0; k < 500; ++k) {
    const double th = rng.uniform(0, 2 * kPi);
    const double delta = sigma * std::pow(10.0, rng.uniform(-4, 0));
    const double rho = rw - delta;
    const double height = rng.uniform(1, 10) * sigma;  // above C, well clear of the bottom
    const Vec3 r0 = pose.centre + Vec3(rho * std::cos(th), rho * std::sin(th), height);
    ASSERT_NEAR(vertical->bounds.gap(Boundary::Wall, pose, r0, Vec3::Zero()).f,
                (rw * rw - rho * rho) / (2 * rw), 1e-12 * sigma);
    // A horizontal heading with an outward component; the speed is known.
    const double heading = th + rng.uniform(-1.2, 1.2), speed = rng.uniform(0.05, 2.0);
    Vec3 v(speed * std::cos(heading), speed * std::sin(heading), 0);
    const Vec3 p = r0 - pose.centre;
    const double a = speed * speed, b = p.x() * v.x() + p.y() * v.y();
    const double c = p.x() * p.x() + p.y() * p.y() - rw * rw;
    const double expected = (-b + std::sqrt(b * b - a * c)) / a;
    // Apex at mid-flight: the ball stays near `height`, away from bottom and lid.
    v.z() = 0.5 * g * expected;
    const Ballistic flight{r0, v, 0.0, g};
    const RootResult res = vertical->bounds.firstContact(Boundary::Wall, flight, 0, expected + 1);
    ASSERT_TRUE(res.contact) << k;
    EXPECT_NEAR(res.time, expected, 1e-10 * expected + 1e-15) << k;
    EXPECT_LE(res.time, expected + 1e-15) << "never after the contact";
    // The contact normal is horizontal and points at the vertical axis.
    const Vec3 n = vertical->bounds.inwardNormal(Boundary::Wall, pose, flight.position(res.time));
    EXPECT_NEAR(n.z(), 0, 1e-15);
    const Vec3 q = flight.position(res.time) - pose.centre;
    EXPECT_NEAR(n.dot(Vec3(q.x(), q.y(), 0).normalized()), -1, 1e-12);
    // The same flight against the tilted wall (model.md M1): another time, as
    // the tilted axis leans by height * tan(gamma) at the particle's height.
    const RootResult exact = tilted->bounds.firstContact(Boundary::Wall, flight, 0, expected + 1);
    if (exact.contact)
      largest_difference = std::max(largest_difference, std::abs(exact.time - res.time));
  }
  EXPECT_GT(largest_difference, 1e-3) << "the approximation should change the wall contact";
}

// The driven vertical wall moves with C: the normal part of its velocity is
// C'.n_w (the gap's rate), its tangential part still the pan's V(x, t) (M2.2).
TEST(VerticalWall, SurfaceVelocityMatchesTheGapRate) {
  const PanParams pan = drivenPan(25.5, 10, 2, 144);
  std::unique_ptr<PanSetup> s(makeSetup(pan, {}, verticalWall()));
  const double rw = pan.radius - 0.5 * s->sigma();
  Rng rng(22);
  for (int k = 0; k < 200; ++k) {
    const PanPose pose = s->kin.pose(rng.uniform(0, 1));
    const double th = rng.uniform(0, 2 * kPi);
    const Vec3 r = pose.centre + Vec3(rw * std::cos(th), rw * std::sin(th), rng.uniform(0.01, 0.2));
    const Vec3 n = s->bounds.inwardNormal(Boundary::Wall, pose, r);
    const Vec3 x = r - 0.5 * s->sigma() * n;
    const Vec3 vw = s->bounds.surfaceVelocity(Boundary::Wall, pose, x, n);
    // A particle moving with the wall has a zero gap rate.
    EXPECT_NEAR(s->bounds.gap(Boundary::Wall, pose, r, vw).df, 0, 1e-12);
    EXPECT_NEAR(vw.dot(n), pose.centre_velocity.dot(n), 1e-12);
    const Vec3 material = PanKinematics::velocityAt(pose, x);
    EXPECT_LT((vw - vw.dot(n) * n - (material - material.dot(n) * n)).norm(), 1e-12);
  }
}

// Random and grazing flights against a brute-force scan of the gap (the
// pattern of test_boundary.cpp), for the default drive and stressed drives.
class VerticalWallRoots : public ::testing::TestWithParam<int> {};
TEST_P(VerticalWallRoots, NeverMissTheFirstContact) {
  const auto all = scenarios();
  const auto& sc = all[GetParam()];
  stressRoots(sc, Boundary::Wall, GetParam() == 0 ? 600 : 150, GetParam() == 0 ? 60 : 20,
              300 + GetParam(), verticalWall());
}
INSTANTIATE_TEST_SUITE_P(Drives, VerticalWallRoots, ::testing::Values(0, 1, 2, 3, 4));

// ------------------------------------------------------- small-angle bottom

// n_a - n = (gamma - sin gamma)(cos phi, sin phi, 0) + (1 - cos gamma) z, so
// the gaps differ by (n_a - n).(r - C) = O(gamma^2) relative to the height
// above the bottom (plus gamma^3 R). Asserted: |f_a - f| <= gamma^2 (f + sigma/2
// + gamma R), and the deviation is really of that order (not zero).
TEST(SmallAngleBottom, GapDiffersByOrderGammaSquared) {
  Rng rng(31);
  for (double tilt_deg : {0.15, 1.5, 5.0, 10.0}) {
    const PanParams pan = drivenPan(25.5, tilt_deg, 0.5, 144);
    std::unique_ptr<PanSetup> approx(makeSetup(pan, {}, smallAngleBottom()));
    std::unique_ptr<PanSetup> exact(makeSetup(pan));
    const double gamma = pan.tilt, sigma = approx->sigma();
    double worst = 0, worst_normal = 0;
    for (int k = 0; k < 3000; ++k) {
      const PanPose pose = exact->kin.pose(rng.uniform(0, 1));
      const double rho = (pan.radius - 0.5 * sigma) * std::sqrt(rng.uniform());
      const double th = rng.uniform(0, 2 * kPi);
      const double z = rng.uniform(0.5, 19.5) * sigma;
      const Vec3 r = exact->kin.toLab(pose, Vec3(rho * std::cos(th), rho * std::sin(th), z));
      const Vec3 v = randomInBall(rng, 1.0);
      for (Boundary b : {Boundary::Bottom, Boundary::Lid}) {
        const GapSample fa = approx->bounds.gap(b, pose, r, v);
        const GapSample fe = exact->bounds.gap(b, pose, r, v);
        const double height = b == Boundary::Bottom ? fe.f + 0.5 * sigma : z;  // above C's plane
        const double scale = height + 0.5 * sigma + gamma * pan.radius;
        worst = std::max(worst, std::abs(fa.f - fe.f) / scale);
      }
      const Vec3 na = approx->bounds.inwardNormal(Boundary::Bottom, pose, r);
      EXPECT_NEAR(na.norm(), 1, 1e-15);
      worst_normal = std::max(worst_normal, std::acos(std::min(1.0, na.dot(pose.normal))));
    }
    EXPECT_LE(worst, gamma * gamma) << tilt_deg << " deg";
    EXPECT_GT(worst, 0.05 * gamma * gamma) << tilt_deg << " deg: expected an O(gamma^2) change";
    // Tilt of n_a / |n_a| is atan(gamma) = gamma - gamma^3 / 3 + ...
    EXPECT_LE(worst_normal, gamma * gamma * gamma / 3 * 1.01 + 1e-15) << tilt_deg << " deg";
  }
}

// A ball dropped from rest onto the static tilted bottom: the small-angle gap
// is n_a.(r - C) - sigma/2 - g s^2 / 2 (n_a has z-component 1), so it touches
// after sqrt(2 f0 / g); after the M2.3 rule with n_a / |n_a| it flies off with
// gap rate n_a.v and touches again 2 n_a.v / g later.
TEST(SmallAngleBottom, DroppedBallBouncesAtThePredictedTimes) {
  for (double tilt_deg : {1.5, 10.0}) {
    PanParams pan;
    pan.frequency = 0;  // static pan
    pan.tilt = degToRad(tilt_deg);
    std::unique_ptr<PanSetup> s(makeSetup(pan, {}, smallAngleBottom()));
    std::unique_ptr<PanSetup> exact(makeSetup(pan));
    const double g = s->g(), sigma = s->sigma();
    const PanPose pose = s->kin.pose(0);
    // n_a = (gamma cos phi, gamma sin phi, 1), phi = -alpha at drive time 0.
    const double phi = -pan.phase_shift;
    const Vec3 na(pan.tilt * std::cos(phi), pan.tilt * std::sin(phi), 1.0);
    Vec3 r = pose.centre + Vec3(0.04, -0.03, 4 * sigma), v = Vec3::Zero();
    const double f0 = na.dot(r - pose.centre) - 0.5 * sigma;
    double t = 0;
    double expected = std::sqrt(2 * f0 / g);
    // The exact model's drop time differs by ~ f0 gamma^2 / 2 relative.
    const RootResult exact_drop =
        exact->bounds.firstContact(Boundary::Bottom, Ballistic{r, v, 0, g}, 0, 10);
    ASSERT_TRUE(exact_drop.contact);
    const double relative_change = std::abs(exact_drop.time - expected) / expected;
    EXPECT_LT(relative_change, pan.tilt * pan.tilt) << tilt_deg;
    EXPECT_GT(relative_change, 1e-3 * pan.tilt * pan.tilt) << tilt_deg;
    for (int bounce = 0; bounce < 10; ++bounce) {
      const Ballistic flight{r, v, t, g};
      const RootResult res = s->bounds.firstContact(Boundary::Bottom, flight, t, t + 10);
      ASSERT_TRUE(res.contact) << tilt_deg << " deg, bounce " << bounce;
      EXPECT_NEAR(res.time, expected, 1e-12 * expected) << tilt_deg << " deg, bounce " << bounce;
      EXPECT_LE(res.time, expected + 1e-14);
      EXPECT_LE(res.iterations, 4) << "the curvature bound g is exact in a static pan";
      t = res.time;
      r = flight.position(t);
      v = flight.velocity(t);
      const Vec3 n = s->bounds.inwardNormal(Boundary::Bottom, pose, r);
      EXPECT_LT((n - na.normalized()).norm(), 1e-15);
      ASSERT_TRUE(
          s->rules.bottomRule(n, s->bounds.surfaceVelocity(Boundary::Bottom, pose, r, n), v));
      // Next contact: root of f + (n_a.v) s - g s^2 / 2 (f within the tolerance).
      const double f = na.dot(r - pose.centre) - 0.5 * sigma, rate = na.dot(v);
      ASSERT_GT(rate, 0);
      expected = t + (rate + std::sqrt(rate * rate + 2 * g * f)) / g;
    }
  }
}

// Random and grazing flights against brute force; the resolved contacts use
// the small-angle surface velocity, whose normal part must match the gap.
class SmallAngleRoots : public ::testing::TestWithParam<int> {};
TEST_P(SmallAngleRoots, NeverMissTheFirstContact) {
  const auto all = scenarios();
  for (Boundary b : {Boundary::Bottom, Boundary::Lid}) {
    SCOPED_TRACE(testing::boundaryName(b));
    stressRoots(all[GetParam()], b, GetParam() == 0 ? 600 : 150, GetParam() == 0 ? 60 : 20,
                400 + GetParam(), smallAngleBottom());
  }
}
INSTANTIATE_TEST_SUITE_P(Drives, SmallAngleRoots, ::testing::Values(0, 1, 2, 3, 4));

// ------------------------------------------------------------- engine runs

// A few hundred particles, default drive, 0.2 s, validation on: no overlap,
// no escape (checked by the engine and again, independently, per frame), and
// the run really differs from the exact model's.
struct ApproximationCase {
  const char* name;
  MaterialParams material;
  ModelApproximations approximations;
};

class ApproximateEngine : public ::testing::TestWithParam<int> {};
TEST_P(ApproximateEngine, ShortDrivenRunStaysValid) {
  const ModelApproximations both{.vertical_wall = true, .small_angle_bottom = true};
  const ApproximationCase cases[] = {{"vertical_wall", {}, verticalWall()},
                                     {"small_angle_bottom", {}, smallAngleBottom()},
                                     {"smooth spheres", smoothSpheres(), {}},
                                     {"all three", smoothSpheres(), both}};
  const ApproximationCase& tc = cases[GetParam()];
  SCOPED_TRACE(tc.name);
  SimConfig c = smallPan(400, 8);
  c.material = tc.material;
  c.approximations = tc.approximations;
  c.engine.validate = true;
  c.pan.drive_start = 0.02;
  expectValidRun(c, 1, 0.2, 0.01, 10000u, 20);

  // Against the exact model from the same bed: a different trajectory; smooth
  // spheres keep zero spins.
  SimConfig exact_config = smallPan(400, 8);
  exact_config.pan.drive_start = 0.02;
  Engine approx(c, makeRandomBed(c, 0.35, 1));
  Engine exact(exact_config, makeRandomBed(exact_config, 0.35, 1));
  approx.advanceTo(0.1);
  exact.advanceTo(0.1);
  const Frame fa = approx.takeFrame(), fe = exact.takeFrame();
  EXPECT_NE(hashFrame(fa), hashFrame(fe));
  if (!tc.material.spin) {
    double largest_spin = 0, largest_exact_spin = 0;
    for (const Vec3& w : fa.spin) largest_spin = std::max(largest_spin, w.norm());
    for (const Vec3& w : fe.spin) largest_exact_spin = std::max(largest_exact_spin, w.norm());
    EXPECT_EQ(largest_spin, 0.0);
    EXPECT_GT(largest_exact_spin, 1.0) << "the exact model spins the particles";
  }
}
INSTANTIATE_TEST_SUITE_P(Approximations, ApproximateEngine, ::testing::Values(0, 1, 2, 3));

// Smooth spheres start spin-free even from a state with spins (a snapshot of a
// rough run).
TEST(SmoothSpheres, EngineZeroesInitialSpins) {
  SimConfig c = smallPan(50, 6);
  c.material.spin = false;
  ParticleState st = makeRandomBed(c, 0.3, 3);
  for (Vec3& w : st.spin) w = Vec3(10, -20, 30);
  Engine engine(c, st);
  engine.advanceTo(0.05);
  for (const Vec3& w : engine.takeFrame().spin) ASSERT_EQ(w, Vec3::Zero());
}

}  // namespace
}  // namespace panflow::sim
