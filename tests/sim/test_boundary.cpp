// Pan kinematics (model.md M1; src/sim/kinematics.cpp) and the boundary root
// finder (M3; include/panflow/sim/boundary.hpp, src/sim/boundary.cpp) against
// dense brute-force sampling of the gap functions.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <vector>

#include "helpers.hpp"
#include "panflow/sim/boundary.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::sim {
namespace {

using testing::checkSearch;
using testing::CheckStats;
using testing::drivenPan;
using testing::makeSetup;
using testing::PanSetup;
using testing::randomUnit;
using testing::Scenario;
using testing::scenarios;
using testing::stressRoots;

const std::vector<PanParams>& kinematicCases() {
  static const std::vector<PanParams> cases = {
      PanParams{}, drivenPan(55, 1.5, 0.5, 30), drivenPan(25.5, 10, 2, 250),
      drivenPan(10, 0.3, 0.1, 0), drivenPan(55, 10, 2, 300)};
  return cases;
}

// ------------------------------------------------------------ kinematics

TEST(Kinematics, NormalTiltAndBottomOffset) {
  Rng rng(1);
  for (const PanParams& p : kinematicCases()) {
    const PanKinematics kin(p);
    const double expected_offset = p.orbit_radius * std::sin(p.tilt) * std::cos(p.phase_shift);
    EXPECT_NEAR(kin.bottomOffset(), expected_offset, 1e-18);
    for (int k = 0; k < 2000; ++k) {
      const double t = rng.uniform(0, 3.0);
      const PanPose pose = kin.pose(t);
      ASSERT_TRUE(pose.moving);
      EXPECT_NEAR(pose.normal.norm(), 1.0, 1e-15);
      EXPECT_NEAR(pose.normal.z(), std::cos(p.tilt), 1e-15);  // fixed tilt
      // (round-off: the phase omega t - alpha is rounded at ~1e-16 omega t)
      EXPECT_NEAR(pose.normal.dot(pose.centre), expected_offset,
                  1e-12 * p.orbit_radius * std::sin(p.tilt) + 1e-18);
      // n precesses counter-clockwise with phase omega t - alpha.
      const double phi = kin.omega() * t - p.phase_shift;
      EXPECT_NEAR(pose.normal.x(), std::sin(p.tilt) * std::cos(phi), 1e-12);
      EXPECT_NEAR(pose.normal.y(), std::sin(p.tilt) * std::sin(phi), 1e-12);
      // The centre orbits counter-clockwise in the horizontal plane.
      EXPECT_NEAR(pose.centre.x(), p.orbit_radius * std::cos(kin.omega() * t), 1e-15);
      EXPECT_NEAR(pose.centre.y(), p.orbit_radius * std::sin(kin.omega() * t), 1e-15);
      EXPECT_EQ(pose.centre.z(), 0.0);
      EXPECT_LE((pose.angular_velocity - kin.omega() * (Vec3::UnitZ() - pose.normal)).norm(),
                1e-12 * kin.omega());
    }
  }
}

TEST(Kinematics, OrientationIsARotationTakingZToN) {
  Rng rng(2);
  for (const PanParams& p : kinematicCases()) {
    const PanKinematics kin(p);
    for (int k = 0; k < 500; ++k) {
      const PanPose pose = kin.pose(rng.uniform(0, 2.0));
      const Eigen::Matrix3d q = kin.orientation(pose);
      EXPECT_LE((q * Vec3::UnitZ() - pose.normal).norm(), 1e-15);
      EXPECT_LE((q.transpose() * q - Eigen::Matrix3d::Identity()).norm(), 1e-14);
      EXPECT_NEAR(q.determinant(), 1.0, 1e-14);
      // toPan and toLab are inverse; the bottom plane is z_pan = 0.
      const Vec3 x = testing::randomInBall(rng, 0.3);
      EXPECT_LE((kin.toLab(pose, kin.toPan(pose, x)) - x).norm(), 1e-15);
      const Vec3 on_bottom =
          kin.toLab(pose, Vec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), 0));
      EXPECT_NEAR(pose.normal.dot(on_bottom), kin.bottomOffset(), 1e-15);
    }
  }
}

TEST(Kinematics, MaterialVelocityIsTheDerivativeOfPanFixedPoints) {
  Rng rng(3);
  for (const PanParams& p : kinematicCases()) {
    const PanKinematics kin(p);
    // Fourth-order central differences on a grid of exactly representable times
    // (h = 2^-17 s, t a multiple of 2^-40 s): truncation ~ h^4 omega^5 |x| / 30 and
    // round-off (mostly of the phase omega t) both ~ 1e-10 m/s.
    const double h = std::ldexp(1.0, -17);
    // Relative round-off of the differences: the phase omega (t + k h) is rounded
    // at ~eps omega t, against a separation omega h.
    const double phase_noise = 4 * std::numeric_limits<double>::epsilon() * 2.0 / h;
    for (int k = 0; k < 1000; ++k) {
      const double t = std::ldexp(std::round(std::ldexp(rng.uniform(0.01, 2.0), 40)), -40);
      const Vec3 xp(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(0, 0.25));
      const PanPose pose = kin.pose(t);
      PanPose at[4];
      const double offsets[4] = {-2, -1, 1, 2};
      for (int i = 0; i < 4; ++i) at[i] = kin.pose(t + offsets[i] * h);
      auto derivative = [&](auto&& value) {
        return Vec3((value(at[0]) - 8 * value(at[1]) + 8 * value(at[2]) - value(at[3])) / (12 * h));
      };
      const Vec3 x = kin.toLab(pose, xp);
      const Vec3 numeric = derivative([&](const PanPose& q) { return kin.toLab(q, xp); });
      const Vec3 v = PanKinematics::velocityAt(pose, x);
      EXPECT_LE((v - numeric).norm(), 1e-9 + phase_noise * v.norm())
          << "f = " << p.frequency << " t = " << t;
      const Vec3 dn = derivative([](const PanPose& q) { return q.normal; });
      EXPECT_LE((pose.normal_rate - dn).norm(), 1e-9 + phase_noise * pose.normal_rate.norm())
          << "f = " << p.frequency << " t = " << t;
      EXPECT_LE((pose.normal_rate - kin.omega() * Vec3::UnitZ().cross(pose.normal)).norm(), 1e-12);
      const Vec3 dc = derivative([](const PanPose& q) { return q.centre; });
      EXPECT_LE((pose.centre_velocity - dc).norm(),
                1e-9 + phase_noise * pose.centre_velocity.norm());
      // The pan does not spin about its own normal: Omega . n = omega (cos gamma - 1).
      EXPECT_NEAR(pose.angular_velocity.dot(pose.normal), kin.omega() * (std::cos(p.tilt) - 1),
                  1e-12 * kin.omega());
    }
  }
}

TEST(Kinematics, RestBeforeDriveStart) {
  PanParams p;
  p.drive_start = 0.3;
  const PanKinematics kin(p);
  const PanPose rest = kin.pose(0.1), start = kin.pose(0.3), later = kin.pose(0.3 + 1e-9);
  EXPECT_FALSE(rest.moving);
  EXPECT_TRUE(start.moving);
  EXPECT_EQ(rest.centre_velocity, Vec3::Zero());
  EXPECT_EQ(rest.angular_velocity, Vec3::Zero());
  EXPECT_EQ(rest.normal_rate, Vec3::Zero());
  EXPECT_EQ(kin.phase(0.1), 0.0);
  // The resting pose is the pose at drive time 0, and the pose is continuous there.
  EXPECT_LE((rest.centre - start.centre).norm(), 1e-18);
  EXPECT_LE((rest.normal - start.normal).norm(), 1e-18);
  EXPECT_LE((later.centre - start.centre).norm(), 1e-9 * p.orbit_radius * kin.omega() * 2);
  EXPECT_NEAR(kin.phase(0.3 + 0.25 / p.frequency), kPi / 2, 1e-9);
  EXPECT_NEAR(kin.period(), 1 / p.frequency, 1e-15);
  PanParams still;
  still.frequency = 0;
  EXPECT_TRUE(std::isinf(PanKinematics(still).period()));
  EXPECT_FALSE(PanKinematics(still).pose(5.0).moving);
}

// model.md M1: a point at polar position (r, theta) of the bottom rises and falls
// as z = -r tan(gamma) cos(omega t - alpha - theta). With Q = Rz(phi) Ry(gamma)
// Rz(-phi) the exact height of the pan point (r cos th, r sin th, 0) is
// -r sin(gamma) cos(phi - theta), so the formula holds up to r (tan - sin) ~
// r gamma^3 / 2: relative error O(gamma^2). Checked for the pan-frame angle and
// for the lab-frame angle of the point about C (they differ at O(gamma^2)).
TEST(Kinematics, SmallAngleBottomHeightFormula) {
  Rng rng(4);
  for (double tilt_deg : {0.15, 0.6, 1.5, 5.0, 10.0}) {
    PanParams p = PanParams{};
    p.tilt = degToRad(tilt_deg);
    const PanKinematics kin(p);
    const double g = p.tilt;
    double worst_pan = 0, worst_lab = 0;
    for (int k = 0; k < 2000; ++k) {
      const double t = rng.uniform(0, 1.0);
      const double r = rng.uniform(0, p.radius), th = rng.uniform(0, 2 * kPi);
      const PanPose pose = kin.pose(t);
      const Vec3 x = kin.toLab(pose, Vec3(r * std::cos(th), r * std::sin(th), 0));
      const double z = x.z() - pose.centre.z();
      const double arg = kin.omega() * t - p.phase_shift;
      const double formula = -r * std::tan(g) * std::cos(arg - th);
      EXPECT_NEAR(z, -r * std::sin(g) * std::cos(arg - th), 1e-15);
      worst_pan = std::max(worst_pan, std::abs(z - formula) / (p.radius * g));
      const Vec3 d = x - pose.centre;
      const double th_lab = std::atan2(d.y(), d.x());
      const double r_lab = std::hypot(d.x(), d.y());
      worst_lab = std::max(
          worst_lab, std::abs(z + r_lab * std::tan(g) * std::cos(arg - th_lab)) / (p.radius * g));
    }
    // Relative to the amplitude R gamma, the error is at most ~gamma^2.
    EXPECT_LE(worst_pan, g * g) << tilt_deg << " deg";
    EXPECT_LE(worst_lab, g * g) << tilt_deg << " deg";
    EXPECT_GT(worst_pan, 0.1 * g * g) << "expected an O(gamma^2) deviation at " << tilt_deg;
  }
}

// ---------------------------------------------------- root finder: basics

TEST(RootFinder, TemplateOnAParabolaAndSinusoids) {
  // f = 1 - t^2 / 2 (|f''| = 1): first root sqrt(2).
  auto parabola = [](double t) { return GapSample{1 - 0.5 * t * t, -t}; };
  RootResult r = firstContact(parabola, 0, 10, 1.0, 1e-14);
  ASSERT_TRUE(r.contact);
  EXPECT_NEAR(r.time, std::sqrt(2.0), 1e-13);
  EXPECT_LE(r.time, std::sqrt(2.0) + 1e-15);  // never after the root
  EXPECT_LE(r.iterations, 3);
  // No root in the window.
  r = firstContact(parabola, 0, 1.0, 1.0, 1e-14);
  EXPECT_FALSE(r.contact);
  EXPECT_EQ(r.time, 1.0);
  // f = 1.02 + cos(5 t) - t/20 (|f''| <= 25): the first root is in the first
  // dip, just before t = pi/5.
  auto wave = [](double t) {
    return GapSample{1.02 + std::cos(5 * t) - t / 20, -5 * std::sin(5 * t) - 1.0 / 20};
  };
  r = firstContact(wave, 0, 10, 25.0, 1e-14, 100000);
  ASSERT_TRUE(r.contact);
  // Brute force.
  double prev = wave(0).f, root = -1;
  for (int k = 1; k <= 1000000; ++k) {
    const double t = 10.0 * k / 1e6;
    const double f = wave(t).f;
    if (f < 0 && prev >= 0) {
      double lo = t - 1e-5, hi = t;
      for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        (wave(mid).f < 0 ? hi : lo) = mid;
      }
      root = hi;
      break;
    }
    prev = f;
  }
  ASSERT_GT(root, 0);
  EXPECT_NEAR(r.time, root, 1e-9);
  EXPECT_LE(r.time, root + 1e-15);
  // A graze within tolerance and receding is stepped over; below, it is a contact.
  auto graze = [](double t) {
    double s = t - 1;
    return GapSample{5e-15 + s * s, 2 * s};
  };
  r = firstContact(graze, 0, 3, 2.0, 1e-14);
  EXPECT_TRUE(r.contact);  // approaching and within tol before t = 1
  EXPECT_LE(r.time, 1.0);
  auto graze2 = [](double t) {
    double s = t - 1;
    return GapSample{2e-14 + s * s, 2 * s};
  };
  r = firstContact(graze2, 0, 3, 2.0, 1e-14, 100000);
  EXPECT_FALSE(r.contact);
  // Starting inside the tolerance and receding (a contact just resolved).
  auto resolved = [](double t) { return GapSample{1e-15 + t - t * t, 1 - 2 * t}; };
  r = firstContact(resolved, 0, 3, 2.0, 1e-14);
  ASSERT_TRUE(r.contact);
  EXPECT_NEAR(r.time, 1.0, 1e-12);
}

// A flight that tops out inside the tolerance band (a particle hopping on the
// bottom by less than the tolerance, the curvature bound well above the true
// curvature): the contact is where the gap closes, not just past the apex.
// Reflected at the apex, such a particle hovered in the band and was
// reflected every minimum step (an event storm of 27 ns bounces at
// 25.5 Hz / 144 deg).
TEST(RootFinder, ApexInsideTheToleranceIsNoContact) {
  const double tol = 1e-14, a = 0.04;
  auto hop = [&](double t) {
    return GapSample{0.9 * tol + 1e-9 * t - 0.5 * a * t * t, 1e-9 - a * t};
  };
  const double root = (1e-9 + std::sqrt(1e-18 + 2 * a * 0.9 * tol)) / a;
  const RootResult r = firstContact(hop, 0, 1e-3, 1.0, tol);
  ASSERT_TRUE(r.contact);
  EXPECT_LE(r.time, root + 1e-15);  // never after the root
  EXPECT_GT(r.time, 0.8 * root) << "contact declared just past the apex";
  EXPECT_LT(hop(r.time).f, 0.5 * tol);
}

// Static pan (frequency 0): the bottom gap is an exact parabola and every
// contact time of a bounce sequence has a closed form.
TEST(RootFinder, StaticPanBounceSequenceIsExactParabola) {
  for (double tilt_deg : {0.0, 1.5, 10.0}) {
    PanParams pan;
    pan.frequency = 0;
    pan.tilt = degToRad(tilt_deg);
    std::unique_ptr<PanSetup> s(makeSetup(pan));
    const double g = s->g(), sigma = s->sigma();
    const PanPose pose = s->kin.pose(0);
    const Vec3 n = pose.normal;
    const double d = s->kin.bottomOffset() + 0.5 * sigma;
    Vec3 r = pose.centre + 4 * sigma * n, v(0.05, -0.03, 0.4);
    double t = 0;
    for (int bounce = 0; bounce < 25; ++bounce) {
      const Ballistic flight{r, v, t, g};
      // n.r(t) - d = f0 + (n.v) s - (g n_z / 2) s^2.
      const double f0 = n.dot(r) - d, b = n.dot(v), a = 0.5 * g * n.z();
      const double expected = t + (b + std::sqrt(b * b + 4 * a * f0)) / (2 * a);
      const RootResult res = s->bounds.firstContact(Boundary::Bottom, flight, t, t + 10);
      ASSERT_TRUE(res.contact) << "bounce " << bounce;
      EXPECT_NEAR(res.time, expected, 1e-12 * expected + 1e-15) << "bounce " << bounce;
      EXPECT_LE(res.time, expected + 1e-14);
      EXPECT_LE(res.iterations, 4) << "the curvature bound is exact in a static pan";
      t = res.time;
      r = flight.position(t);
      v = flight.velocity(t);
      ASSERT_TRUE(s->rules.bottomRule(n, Vec3::Zero(), v));
    }
  }
  // The side wall of a static upright pan: a straight horizontal chord.
  PanParams pan;
  pan.frequency = 0;
  pan.tilt = 0;
  std::unique_ptr<PanSetup> s(makeSetup(pan));
  const double rw = pan.radius - 0.5 * s->sigma();
  Rng rng(5);
  for (int k = 0; k < 500; ++k) {
    const Vec3 p(rng.uniform(-0.5, 0.5) * rw, rng.uniform(-0.5, 0.5) * rw, 0.05);
    const double heading = rng.uniform(0, 2 * kPi), speed = rng.uniform(0.2, 2.0);
    Vec3 v(speed * std::cos(heading), speed * std::sin(heading), 0);
    const double a = v.x() * v.x() + v.y() * v.y(), b = p.x() * v.x() + p.y() * v.y();
    const double c = p.x() * p.x() + p.y() * p.y() - rw * rw;
    const double expected = (-b + std::sqrt(b * b - a * c)) / a;
    // Apex at mid-flight, so the ball stays near the pan's height (far above the
    // bottom, rho^2 = |p|^2 - (p.n)^2 loses digits to cancellation).
    v.z() = 0.5 * s->g() * expected;
    const Ballistic flight{p + Vec3(pan.orbit_radius, 0, 0), v, 0.0, s->g()};
    const RootResult res = s->bounds.firstContact(Boundary::Wall, flight, 0, expected + 1.0);
    ASSERT_TRUE(res.contact);
    EXPECT_NEAR(res.time, expected, 1e-12 * expected);
    EXPECT_LE(res.time, expected + 1e-15);
  }
}

// ------------------------------------ which shells can reach a boundary

// mayReach(b, c, delta) = false promises that no point within delta of c
// touches boundary b at any time: sample points of such balls at random
// times (drive on, before the drive, every approximation) and check the gap.
TEST(MayReach, FalseOnlyWhenNoPointOfTheBallCanTouch) {
  Rng rng(91);
  const double sigma = MaterialParams{}.sigma;
  int refused = 0, allowed = 0, near_misses = 0;
  for (const Scenario& sc : scenarios())
    for (int variant = 0; variant < 3; ++variant) {
      ModelApproximations a;
      a.vertical_wall = variant == 1;
      a.small_angle_bottom = variant == 2;
      std::unique_ptr<PanSetup> s(makeSetup(sc.pan, {}, a));
      const double rw = sc.pan.radius, top = sc.pan.lid_height;
      for (int k = 0; k < 4000; ++k) {
        const double delta = rng.uniform(0, 0.6) * sigma;
        const double rho = rw * std::sqrt(rng.uniform(0, 1.1)), th = rng.uniform(0, 2 * kPi);
        const Vec3 c(rho * std::cos(th), rho * std::sin(th), rng.uniform(-sigma, top + sigma));
        for (Boundary b : {Boundary::Bottom, Boundary::Wall, Boundary::Lid}) {
          if (s->bounds.mayReach(b, c, delta)) {
            ++allowed;
            continue;
          }
          ++refused;
          double closest = std::numeric_limits<double>::infinity();
          for (int q = 0; q < 40; ++q) {
            const Vec3 x = c + delta * std::cbrt(rng.uniform()) * randomUnit(rng);
            const PanPose pose = s->kin.pose(rng.uniform(-0.1, 1.0));
            closest = std::min(closest, s->bounds.gap(b, pose, x, Vec3::Zero()).f);
          }
          ASSERT_GT(closest, s->tol)
              << sc.name << " variant " << variant << " boundary " << testing::boundaryName(b)
              << " centre " << c.transpose() << " delta " << delta;
          near_misses += closest < 0.05 * sigma;
        }
      }
    }
  // Both answers occur, and the bound is not so loose that nothing comes close.
  EXPECT_GT(refused, 10000);
  EXPECT_GT(allowed, 10000);
  EXPECT_GT(near_misses, 20);
}

// ---------------------------------------- root finder vs brute force

class RootsVsBruteForce : public ::testing::TestWithParam<int> {};

// Fast versions (the sanitizer run executes these); slow_engine.cpp runs 3000
// random flights per boundary and drive, with other seeds.
TEST_P(RootsVsBruteForce, Default) {
  const Boundary b = static_cast<Boundary>(GetParam());
  stressRoots(scenarios()[0], b, 1000, 100, 100 + GetParam());
}

TEST_P(RootsVsBruteForce, StressedDrives) {
  const Boundary b = static_cast<Boundary>(GetParam());
  const auto all = scenarios();
  for (std::size_t k = 1; k < all.size(); ++k)
    stressRoots(all[k], b, 150, 20, 200 + 10 * k + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Boundaries, RootsVsBruteForce, ::testing::Values(0, 1, 2),
                         [](const ::testing::TestParamInfo<int>& i) {
                           return std::string(
                               testing::boundaryName(static_cast<Boundary>(i.param)));
                         });

}  // namespace
}  // namespace panflow::sim
