// The soft-sphere DEM (src/dem; model.md M1, M2 as forces, M4): binary
// collisions against the analytic spring-dashpot, a resting bed's weight on
// the bottom, energy conservation of the integrator, failure detection,
// elastic contacts with the moving walls, the vibrating pan, determinism; and
// a disabled benchmark (run it with --gtest_also_run_disabled_tests).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/dem/contact.hpp"
#include "panflow/dem/engine.hpp"
#include "panflow/sim/initial.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::dem {
namespace {

using sim::Frame;
using sim::ParticleState;
using sim::SimConfig;

// A static pan (frequency 0: PanKinematics never moves it) of radius
// `radius_sigma`, lid at 12 sigma.
SimConfig staticPan(long n, double radius_sigma) {
  SimConfig c;
  c.particles = n;
  c.pan.frequency = 0;
  c.pan.radius = radius_sigma * c.material.sigma;
  c.pan.lid_height = 12 * c.material.sigma;
  return c;
}

// Undamped linear contact time and damping ratio, written out independently.
double analyticContactTime(double k, double m_eff, double e) {
  const double l = std::log(e);
  const double zeta = -l / std::sqrt(kPi * kPi + l * l);
  return kPi * std::sqrt(m_eff / k) / std::sqrt(1 - zeta * zeta);
}

struct Collision {
  double restitution;  // -(relative normal velocity after) / (before)
  double duration;     // time with overlap, crossings interpolated linearly
};

// Two spheres approaching head-on at relative speed `speed` in a static pan
// without gravity; frames every step of dt = t_c/100.
Collision headOn(const std::string& model, double restitution, double speed) {
  SimConfig c = staticPan(2, 12.5);
  c.material.gravity = 0;
  c.material.restitution = restitution;
  const double sigma = c.material.sigma;
  DemParams p;
  p.model = model;
  p.steps_per_contact = 100;
  ParticleState st;
  const Vec3 mid(0, 0, 6 * sigma);
  st.position = {mid - Vec3(0.6 * sigma, 0, 0), mid + Vec3(0.6 * sigma, 0, 0)};
  st.velocity = {Vec3(0.5 * speed, 0, 0), Vec3(-0.5 * speed, 0, 0)};
  st.spin = {Vec3::Zero(), Vec3::Zero()};
  DemEngine engine(c, st, 0, p);
  const double dt = engine.timeStep();
  double prev_gap = 0.2 * sigma, t_in = -1, t_out = -1;
  for (int k = 1; k < 100000 && t_out < 0; ++k) {
    engine.advanceTo(k * dt);
    const Frame f = engine.takeFrame();
    const double gap = (f.position[1] - f.position[0]).norm() - sigma;
    if (prev_gap >= 0 && gap < 0) t_in = f.time - dt * gap / (gap - prev_gap);
    if (prev_gap < 0 && gap >= 0) t_out = f.time - dt * gap / (gap - prev_gap);
    prev_gap = gap;
  }
  engine.advanceTo(engine.time() + 5 * dt);
  const Frame f = engine.takeFrame();
  return {(f.velocity[1] - f.velocity[0]).x() / speed, t_out - t_in};
}

TEST(DemCollision, LinearHeadOnGivesRestitutionAndContactTime) {
  for (double e : {0.6, 0.9}) {
    const Collision col = headOn("linear", e, 0.5);
    EXPECT_NEAR(col.restitution, e, 0.02 * e) << "e = " << e;
    const sim::MaterialParams m;
    const double tc = analyticContactTime(DemParams{}.stiffness, m.mass / 2, e);
    EXPECT_NEAR(col.duration, tc, 0.02 * tc) << "e = " << e;
  }
}

TEST(DemCollision, LinearRestitutionDoesNotDependOnSpeed) {
  for (double v : {0.05, 2.0}) EXPECT_NEAR(headOn("linear", 0.6, v).restitution, 0.6, 0.012) << v;
}

TEST(DemCollision, HertzHeadOnGivesRestitutionAtAnySpeed) {
  const SimConfig c;
  const ContactLaws laws =
      deriveContactLaws(c.material, c.approximations, DemParams{.model = "hertz"});
  for (double v : {0.1, 0.5, 2.0}) {
    const Collision col = headOn("hertz", 0.6, v);
    EXPECT_NEAR(col.restitution, 0.6, 0.012) << "v = " << v;
    // Hertz contacts shorten with speed as v^(-1/5); calibrated at 0.5 m/s.
    const double tc = laws.pair.contact_time * std::pow(v / 0.5, -0.2);
    EXPECT_NEAR(col.duration, tc, 0.03 * tc) << "v = " << v;
  }
}

TEST(DemCollision, ObliqueFrictionalCollisionConservesMomentaAndCouplesSpin) {
  SimConfig c = staticPan(2, 12.5);
  c.material.gravity = 0;
  const double sigma = c.material.sigma, m = c.material.mass;
  const double inertia = m * sigma * sigma / 10;
  ParticleState st;
  const Vec3 mid(0.01, -0.02, 6 * sigma);
  st.position = {mid + Vec3(-0.6 * sigma, -0.2 * sigma, 0.1 * sigma),
                 mid + Vec3(0.6 * sigma, 0.2 * sigma, -0.1 * sigma)};
  st.velocity = {Vec3(0.4, 0.1, 0.05), Vec3(-0.3, -0.2, 0.1)};
  st.spin = {Vec3(20, -50, 10), Vec3(0, 30, -40)};
  auto momenta = [&](const Frame& f, Vec3& p, Vec3& l, double& e) {
    p.setZero(), l.setZero(), e = 0;
    for (int i = 0; i < 2; ++i) {
      p += m * f.velocity[i];
      l += m * f.position[i].cross(f.velocity[i]) + inertia * f.spin[i];
      e += 0.5 * m * f.velocity[i].squaredNorm() + 0.5 * inertia * f.spin[i].squaredNorm();
    }
  };
  DemEngine engine(c, st);
  Vec3 p0, l0, p1, l1;
  double e0, e1;
  momenta(engine.takeFrame(), p0, l0, e0);
  engine.advanceTo(0.01);
  const Frame f = engine.takeFrame();
  momenta(f, p1, l1, e1);
  ASSERT_EQ(f.counts.by_kind[static_cast<int>(sim::EventKind::Pair)], 1u) << "no collision";
  EXPECT_LT((p1 - p0).norm(), 1e-12 * p0.norm());
  EXPECT_LT((l1 - l0).norm(), 1e-12 * (m * mid.norm() * 0.5 + inertia * 50));
  EXPECT_LT(e1, e0);
  // Friction turned the spins (a frictionless contact leaves them alone).
  EXPECT_GT((f.spin[0] - st.spin[0]).norm(), 1.0);
  EXPECT_GT((f.spin[1] - st.spin[1]).norm(), 1.0);
}

TEST(DemContact, DefaultsKeepTheImpactOverlapBelowOnePercent) {
  const SimConfig c;
  const ContactLaws laws = deriveContactLaws(c.material, c.approximations, DemParams{});
  const double v = DemParams{}.reference_speed, sigma = c.material.sigma;
  EXPECT_LE(v * std::sqrt(laws.bottom.mass / laws.bottom.stiffness), 0.01 * sigma);
  EXPECT_LE(v * std::sqrt(laws.pair.mass / laws.pair.stiffness), 0.01 * sigma);
  EXPECT_NEAR(laws.time_step, laws.shortest_contact_time / 25, 1e-12);
  EXPECT_THROW(deriveContactLaws(c.material, c.approximations, DemParams{.model = "hooke"}),
               InputError);
}

// ------------------------------------------------------------ resting bed

TEST(DemBed, RestingBedWeighsOnTheBottom) {
  SimConfig c = staticPan(150, 6);
  c.engine.record_bottom_hits = true;
  DemEngine engine(c, sim::makeRandomBed(c, 0.35, 7));
  engine.advanceTo(0.5);  // settle
  (void)engine.takeFrame();
  const double t0 = engine.time(), t1 = 0.7;
  double impulse = 0, kinetic = 0;
  long hits = 0;
  for (double t = t0 + 0.01; t <= t1 + 1e-9; t += 0.01) {
    engine.advanceTo(t);
    const Frame f = engine.takeFrame();
    for (const sim::BottomHit& h : f.bottom_hits) {
      impulse += h.impulse;
      ++hits;
      EXPECT_LE(std::hypot(h.x, h.y), c.pan.radius) << "hit outside the bottom";
      EXPECT_GE(h.time, f.time - 0.01 - 1e-12);
      EXPECT_LE(h.time, f.time);
    }
    kinetic = 0;
    for (const Vec3& v : f.velocity) kinetic += 0.5 * c.material.mass * v.squaredNorm();
  }
  const double weight = c.particles * c.material.mass * c.material.gravity * std::cos(c.pan.tilt);
  const double force = impulse / (t1 - t0);
  std::cout << "[dem] bed of " << c.particles << ": bottom force " << force << " N, weight "
            << weight << " N, " << hits << " hit records, kinetic energy " << kinetic << " J\n";
  EXPECT_NEAR(force, weight, 0.02 * weight);
  // Settled: kinetic energy far below that of a drop of 0.01 sigma.
  EXPECT_LT(kinetic, 0.01 * c.particles * c.material.mass * c.material.gravity * c.material.sigma);
}

// ------------------------------------------------------------ energy

// Elastic smooth spheres (e = 1, mu = 0) bouncing in a static pan under
// gravity: the worst |E(t) - E(0)| over the run, relative to the initial
// kinetic energy; E = kinetic + m g z + (1/2) k d^2 of every contact.
struct EnergyRun {
  double worst_error;
  std::uint64_t contacts;
};

EnergyRun elasticRun(double steps_per_contact, double t_end) {
  SimConfig c = staticPan(60, 4);
  c.material.restitution = c.material.bottom_restitution = c.material.wall_restitution = 1;
  c.material.friction = 0;
  DemParams p;
  p.steps_per_contact = steps_per_contact;
  ParticleState st = sim::makeRandomBed(c, 0.3, 3);
  sim::Rng rng(4);
  for (Vec3& v : st.velocity) v = Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.4;
  const double m = c.material.mass, g = c.material.gravity, sigma = c.material.sigma;
  const double k = p.stiffness, R = c.pan.radius;
  const sim::PanKinematics kin(c.pan);
  const sim::PanPose pose = kin.pose(0);
  auto energy = [&](const std::vector<Vec3>& r, const std::vector<Vec3>& v) {
    double e = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      e += 0.5 * m * v[i].squaredNorm() + m * g * r[i].z();
      for (std::size_t j = i + 1; j < r.size(); ++j) {
        const double d = sigma - (r[i] - r[j]).norm();
        if (d > 0) e += 0.5 * k * d * d;
      }
      const double height = pose.normal.dot(r[i]) - kin.bottomOffset();
      const Vec3 p_axis = r[i] - pose.centre;
      const double rho = (p_axis - p_axis.dot(pose.normal) * pose.normal).norm();
      for (double d :
           {0.5 * sigma - height, rho + 0.5 * sigma - R, 0.5 * sigma - (c.pan.lid_height - height)})
        if (d > 0) e += 0.5 * k * d * d;
    }
    return e;
  };
  double kinetic0 = 0;
  for (const Vec3& v : st.velocity) kinetic0 += 0.5 * m * v.squaredNorm();
  const double e0 = energy(st.position, st.velocity);
  DemEngine engine(c, st, 0, p);
  EnergyRun out{0, 0};
  for (double t = 0.002; t <= t_end + 1e-9; t += 0.002) {
    engine.advanceTo(t);
    const Frame f = engine.takeFrame();
    out.worst_error =
        std::max(out.worst_error, std::abs(energy(f.position, f.velocity) - e0) / kinetic0);
    out.contacts =
        f.counts.by_kind[0] + f.counts.by_kind[1] + f.counts.by_kind[2] + f.counts.by_kind[3];
  }
  return out;
}

TEST(DemEnergy, ElasticGasConservesEnergyAndTheErrorFallsWithTheStep) {
  const EnergyRun fine = elasticRun(50, 0.3);
  const EnergyRun coarse = elasticRun(10, 0.3);
  std::cout << "[dem] elastic gas: " << fine.contacts << " contacts, worst energy error "
            << fine.worst_error << " (t_c/50), " << coarse.worst_error << " (t_c/10, "
            << coarse.contacts << " contacts)\n";
  EXPECT_GT(fine.contacts, 500u);
  // Velocity Verlet: the energy error of a contact is ~ (omega dt)^2 / 8.
  EXPECT_LT(fine.worst_error, 1e-3);
  // Second order: 5x the step, ~25x the error (at least 8x here).
  EXPECT_GT(coarse.worst_error, 8 * fine.worst_error);
}

// ------------------------------------------------------------ failures

SimConfig vibratingPan(long n, double radius_sigma) {
  SimConfig c;  // M4 defaults: f = 25.5 Hz, alpha = 144 deg, gamma = 1.5 deg, A_c = 0.5 sigma
  c.particles = n;
  c.pan.radius = radius_sigma * c.material.sigma;
  return c;
}

// Running `engine` to t fails with a PhysicsError of `kind` for a particle,
// and the diagnosis asks for a smaller step; `run` names the run.
void expectTooLargeStep(DemEngine& engine, double t, FailureKind kind, const std::string& run) {
  try {
    engine.advanceTo(t);
    FAIL() << run << " ran for " << t << " s without a failure";
  } catch (const PhysicsError& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_GE(e.particle(), 0);
    EXPECT_NE(std::string(e.what()).find("use dt <="), std::string::npos) << e.what();
    std::cout << "[dem] " << e.what() << "\n";
  }
}

TEST(DemFailure, TooLargeStepIsAnOverlap) {
  const SimConfig c = vibratingPan(300, 6);
  const ContactLaws laws = deriveContactLaws(c.material, c.approximations, DemParams{});
  DemParams p;
  p.time_step = laws.shortest_contact_time;  // dt = t_c
  DemEngine engine(c, sim::makeRandomBed(c, 0.35, 11), 0, p);
  expectTooLargeStep(engine, 0.5, FailureKind::Overlap, "dt = t_c");
}

// Spheres released at rest from the densest lattice (falls of ~0.02 sigma): a
// soft spring that takes these impacts carries a shallow bed but not a deep one.
ParticleState releasedAtRest(const SimConfig& c) {
  ParticleState st = sim::makeRandomBed(c, 0.5, 5);
  for (Vec3& v : st.velocity) v.setZero();
  return st;
}

TEST(DemFailure, SoftSpringUnderADeepBedIsAnOverlap) {
  DemParams p;
  p.stiffness = 100;                           // one layer's weight sinks m g / k = 0.8% sigma
  const SimConfig shallow = staticPan(15, 3);  // one layer
  DemEngine ok(shallow, releasedAtRest(shallow), 0, p);
  EXPECT_NO_THROW(ok.advanceTo(0.4));
  EXPECT_LT(ok.maxOverlap(), p.max_overlap);
  SimConfig deep = staticPan(250, 3);  // ~13 layers
  deep.pan.lid_height = 20 * deep.material.sigma;
  DemEngine engine(deep, releasedAtRest(deep), 0, p);
  try {
    engine.advanceTo(1.0);
    FAIL() << "a deep bed on k_n = 100 N/m settled without a failure";
  } catch (const PhysicsError& e) {
    EXPECT_EQ(e.kind(), FailureKind::Overlap) << e.what();
    EXPECT_NE(std::string(e.what()).find("too soft"), std::string::npos) << e.what();
    std::cout << "[dem] " << e.what() << "\n";
  }
}

TEST(DemFailure, EscapeAndNanAreDetected) {
  const SimConfig c = staticPan(2, 6);
  ParticleState st;
  st.position = {Vec3(0, 0, 3 * c.material.sigma), Vec3(0, 0, -c.material.sigma)};  // below
  st.velocity = {Vec3::Zero(), Vec3::Zero()};
  try {
    DemEngine engine(c, st);
    FAIL() << "a particle below the bottom was accepted";
  } catch (const PhysicsError& e) {
    EXPECT_EQ(e.kind(), FailureKind::Escape);
    EXPECT_EQ(e.particle(), 1);
  }
  st.position[1] = Vec3(0, 3 * c.material.sigma, 3 * c.material.sigma);
  st.velocity[1].x() = std::nan("");
  EXPECT_THROW(DemEngine(c, st), PhysicsError);
}

TEST(DemFailure, UnstableStepWithALaxOverlapLimitIsAnEnergyBlowUp) {
  // A bed settling in a static pan with dt = t_c/1.2 (omega dt = 2.6 > 2 for
  // a pair: velocity Verlet is unstable) and an overlap limit too lax to
  // catch it: the speed limit trips instead.
  const SimConfig c = staticPan(300, 6);
  DemParams p;
  p.steps_per_contact = 1.2;
  p.max_overlap = 0.49;
  DemEngine engine(c, sim::makeRandomBed(c, 0.5, 3), 0, p);
  expectTooLargeStep(engine, 0.5, FailureKind::Energy, "dt = t_c/1.2");
}

// A fast wall impact: the diagnosis names the impact speed (the approach rate
// when the contact began, not the slower rate at the deepest point) and a
// stiffness that takes it, and that stiffness does. Such impacts are real in
// the driven pan (f = 25 Hz, alpha = 0): the elastic, moving wall and lid of
// M2.2 speed up particles above the bed to several times the wall speed, in
// the event-driven engine as well.
TEST(DemFailure, FastWallImpactNamesItsSpeedAndTheStiffnessThatTakesIt) {
  SimConfig c = staticPan(1, 4);
  c.material.gravity = 0;
  const double sigma = c.material.sigma, speed = 4;
  ParticleState st;
  st.position = {Vec3(c.pan.radius - 0.6 * sigma, 0, 3 * sigma)};
  st.velocity = {Vec3(speed, 0, 0)};
  st.spin = {Vec3::Zero()};
  double suggested = 0;
  try {
    DemEngine engine(c, st);  // k_n = 2e4 N/m: 4 m/s sinks 4 sqrt(m/k_n) = 0.074 sigma
    engine.advanceTo(0.01);
    FAIL() << "a 4 m/s wall impact on k_n = 2e4 N/m did not overlap by 0.05 sigma";
  } catch (const PhysicsError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.kind(), FailureKind::Overlap) << what;
    EXPECT_NE(what.find("side wall"), std::string::npos) << what;
    const std::size_t impact = what.find("impact speed ");
    ASSERT_NE(impact, std::string::npos) << what;
    EXPECT_NEAR(std::stod(what.substr(impact + 13)), speed, 0.01 * speed) << what;
    EXPECT_NE(what.find("too soft"), std::string::npos) << what;
    const std::size_t at = what.find("to >= ");
    ASSERT_NE(at, std::string::npos) << what;
    suggested = std::stod(what.substr(at + 6));
    std::cout << "[dem] " << what << "\n";
  }
  // Undamped (e = 1): k_n >= m (v / (max_overlap sigma))^2.
  const double needed = c.material.mass * std::pow(speed / (DemParams{}.max_overlap * sigma), 2);
  EXPECT_NEAR(suggested, needed, 0.01 * needed);
  DemEngine stiff(c, st, 0, DemParams{.stiffness = 1.05 * suggested});
  EXPECT_NO_THROW(stiff.advanceTo(0.01));
  EXPECT_LT(stiff.maxOverlap(), DemParams{}.max_overlap);
}

// ------------------------------------------------------------ moving walls

// One smooth sphere (mu = 0, no gravity) flying about the driven pan of M1
// at f = 25.5 Hz, alpha = 0, where the side wall near the lid moves fastest
// (A_c omega + |Omega| H = 1.9 m/s). Each contact with the side wall, the lid
// or the bottom, entered and left without touching another surface, gives
// the normal velocity relative to the surface's own velocity V(x_c, t) (M1)
// at the contact point when the overlap begins and ends (crossings
// interpolated in the free flight, evaluated with the pan's pose at that
// instant). The side wall and lid are elastic (M2.2) and so, here, is the
// bottom: in the surface's frame the contact must return the impact speed,
// whatever the surface's motion added in the lab frame.
struct WallBounce {
  int surface;  // 0 bottom, 1 side wall, 2 lid
  double approach, recession;
};

std::vector<WallBounce> movingWallBounces(const DemParams& params, double t_end) {
  SimConfig c;
  c.particles = 1;
  c.pan.phase_shift = 0;
  c.material.gravity = 0;
  c.material.friction = 0;
  c.material.bottom_restitution = 1;  // no bottom traction either
  const double sigma = c.material.sigma, R = c.pan.radius, H = c.pan.lid_height;
  ParticleState st;
  st.position = {Vec3(0.3 * R, -0.2 * R, 15 * sigma)};
  st.velocity = {Vec3(1.3, 0.45, 1.0)};
  st.spin = {Vec3::Zero()};
  const sim::PanKinematics kin(c.pan);
  // Gaps (>= 0: free) and the inward normal and contact point of each surface.
  auto gaps = [&](double t, const Vec3& r, double gap[3], Vec3 inward[3], Vec3 contact[3]) {
    const sim::PanPose pose = kin.pose(t);
    const double h = pose.normal.dot(r) - kin.bottomOffset();
    const Vec3 p = r - pose.centre;
    const Vec3 radial = p - p.dot(pose.normal) * pose.normal;
    gap[0] = h - 0.5 * sigma, inward[0] = pose.normal;
    gap[1] = R - radial.norm() - 0.5 * sigma, inward[1] = -radial.normalized();
    gap[2] = H - h - 0.5 * sigma, inward[2] = -pose.normal;
    for (int s = 0; s < 3; ++s) contact[s] = r - (0.5 * sigma + std::min(gap[s], 0.0)) * inward[s];
    return pose;
  };
  // Normal velocity relative to surface s at time t of a free flight (r0, v)
  // that is at r0 at time t0.
  auto relative = [&](int s, double t, double t0, const Vec3& r0, const Vec3& v) {
    double gap[3];
    Vec3 inward[3], contact[3];
    const sim::PanPose pose = gaps(t, r0 + (t - t0) * v, gap, inward, contact);
    return (v - sim::PanKinematics::velocityAt(pose, contact[s])).dot(inward[s]);
  };
  DemEngine engine(c, st, 0, params);
  const double dt = engine.timeStep();
  std::vector<WallBounce> out;
  double prev_gap[3];
  Vec3 inward[3], contact[3];
  gaps(0, st.position[0], prev_gap, inward, contact);
  Vec3 prev_r = st.position[0], prev_v = st.velocity[0];
  double prev_t = 0, approach = 0;
  int open = -1;  // the surface being touched, -1 none
  bool clean = true;
  for (long k = 1; k * dt <= t_end; ++k) {
    engine.advanceTo(k * dt);
    const Frame f = engine.takeFrame();
    double gap[3];
    gaps(f.time, f.position[0], gap, inward, contact);
    for (int s = 0; s < 3; ++s) {
      if (prev_gap[s] >= 0 && gap[s] < 0) {  // begins: free flight before
        const double t_in = prev_t + (f.time - prev_t) * prev_gap[s] / (prev_gap[s] - gap[s]);
        if (open >= 0) clean = false;
        open = s;
        approach = -relative(s, t_in, prev_t, prev_r, prev_v);
      } else if (prev_gap[s] < 0 && gap[s] >= 0 && open == s) {  // ends: free flight after
        const double t_out = prev_t + (f.time - prev_t) * prev_gap[s] / (prev_gap[s] - gap[s]);
        if (clean)
          out.push_back({s, approach, relative(s, t_out, f.time, f.position[0], f.velocity[0])});
        open = -1;
        clean = true;
      } else if (gap[s] < 0 && open != s) {
        clean = false;
      }
      prev_gap[s] = gap[s];
    }
    prev_r = f.position[0], prev_v = f.velocity[0], prev_t = f.time;
  }
  return out;
}

// The pan's fastest wall speed, A_c omega + |Omega| (R + H_lid) (M1: |Omega| =
// 2 omega sin(gamma/2)), written out independently of the engine.
double fastestWallSpeed(const SimConfig& c) {
  const double omega = 2 * kPi * c.pan.frequency;
  return c.pan.orbit_radius * omega +
         2 * omega * std::sin(0.5 * c.pan.tilt) * (c.pan.radius + c.pan.lid_height);
}

TEST(DemMovingWall, ElasticWallAndLidReturnTheImpactSpeedInTheirFrame) {
  // Stiff enough for the impacts of this flight (up to 0.05 sigma sqrt(k/m) =
  // 8.6 m/s): the default spring stops it with an overlap (next test).
  const std::vector<WallBounce> bounces = movingWallBounces(DemParams{.stiffness = 2e5}, 0.7);
  int by_surface[3] = {0, 0, 0};
  double worst = 0, fastest = 0;
  for (const WallBounce& b : bounces) {
    ++by_surface[b.surface];
    ASSERT_GT(b.approach, 0) << "surface " << b.surface;
    fastest = std::max(fastest, b.approach);
    // Elastic in the surface's frame; 2.5 mm/s for grazing contacts.
    const double error = (b.recession - b.approach) / (b.approach + 0.5);
    worst = std::max(worst, std::abs(error));
    EXPECT_NEAR(error, 0, 0.005) << "surface " << b.surface << ": approach " << b.approach
                                 << " m/s, recession " << b.recession << " m/s";
  }
  std::cout << "[dem] moving elastic walls: " << by_surface[0] << " bottom, " << by_surface[1]
            << " side wall, " << by_surface[2] << " lid contacts, fastest impact " << fastest
            << " m/s; worst relative error of the recession speed " << worst << "\n";
  EXPECT_GE(by_surface[1], 5);
  EXPECT_GE(by_surface[2], 1);
  EXPECT_GE(by_surface[0], 1);
  // The wall did work: an impact faster than the particle's initial speed
  // (1.7 m/s) plus the fastest wall speed can only follow earlier bounces.
  EXPECT_GT(fastest, 1.7 + fastestWallSpeed(SimConfig{}));
}

TEST(DemMovingWall, FastImpactOnTheMovingWallIsDiagnosedAsTheModelsFermiAcceleration) {
  SimConfig c;
  c.pan.phase_shift = 0;
  std::string what;
  try {
    movingWallBounces(DemParams{}, 0.7);
    FAIL() << "the flight at the default k_n = 2e4 N/m ran without an overlap";
  } catch (const PhysicsError& e) {
    what = e.what();
    std::cout << "[dem] " << what << "\n";
  }
  EXPECT_NE(what.find("overlaps the side wall"), std::string::npos) << what;
  EXPECT_NE(what.find("Not an energy error"), std::string::npos) << what;
  EXPECT_NE(what.find("Fermi acceleration"), std::string::npos) << what;
  EXPECT_NE(what.find("engine.method = \"event-driven\""), std::string::npos) << what;
  // The stiffness it asks for takes wall impacts of 5 times the wall speed
  // within max_overlap (undamped: k_n >= m (5 V / (max_overlap sigma))^2),
  // and this flight with it.
  const std::size_t at = what.find("need dem.stiffness >= ");
  ASSERT_NE(at, std::string::npos) << what;
  const double suggested = std::stod(what.substr(at + 22));
  const double needed =
      c.material.mass *
      std::pow(5 * fastestWallSpeed(c) / (DemParams{}.max_overlap * c.material.sigma), 2);
  EXPECT_NEAR(suggested, needed, 0.01 * needed);
  EXPECT_NO_THROW(movingWallBounces(DemParams{.stiffness = suggested}, 0.7));
}

// ------------------------------------------------------------ vibrating pan

class DemPanModels : public ::testing::TestWithParam<const char*> {};

TEST_P(DemPanModels, VibratingBedStaysInThePanAndFollowsTheBottom) {
  const SimConfig c = vibratingPan(300, 6);
  const sim::PanKinematics kin(c.pan);
  const double sigma = c.material.sigma;
  const double limit = DemParams{}.max_overlap * sigma;
  DemEngine engine(c, sim::makeRandomBed(c, 0.35, 21), 0, DemParams{.model = GetParam()});
  double worst_depth = 0, highest_mean = 0;
  int fewest_near_bottom = c.particles;
  for (int k = 1; k <= 200; ++k) {  // 0.2 s = 5 pan periods
    ASSERT_NO_THROW(engine.advanceTo(1e-3 * k));
    const Frame f = engine.takeFrame();
    const sim::PanPose pose = kin.pose(f.time);
    double mean_height = 0;
    int near_bottom = 0;
    for (const Vec3& r : f.position) {
      const double height = pose.normal.dot(r) - kin.bottomOffset();
      const Vec3 p = r - pose.centre;
      const double rho = (p - p.dot(pose.normal) * pose.normal).norm();
      worst_depth = std::max({worst_depth, 0.5 * sigma - height, rho + 0.5 * sigma - c.pan.radius,
                              height + 0.5 * sigma - c.pan.lid_height});
      mean_height += height / c.particles;
      near_bottom += height < 0.6 * sigma;
    }
    highest_mean = std::max(highest_mean, mean_height);
    if (k > 50) fewest_near_bottom = std::min(fewest_near_bottom, near_bottom);
  }
  std::cout << "[dem] vibrating bed (" << GetParam() << "): deepest overlap " << worst_depth / sigma
            << " sigma, highest mean height " << highest_mean / sigma
            << " sigma, fewest near the bottom " << fewest_near_bottom << ", " << engine.steps()
            << " steps\n";
  EXPECT_LE(worst_depth, limit);
  // The bed (about 3 layers) rides on the bottom: it is not thrown up and
  // a good part of it stays in contact at every frame after 50 ms.
  EXPECT_LT(highest_mean, 4 * sigma);
  EXPECT_GT(fewest_near_bottom, c.particles / 10);
}

INSTANTIATE_TEST_SUITE_P(Models, DemPanModels, ::testing::Values("linear", "hertz"));

TEST(DemPan, SameInputsGiveBitIdenticalFrames) {
  SimConfig c = vibratingPan(200, 5);
  c.engine.record_bottom_hits = true;
  const ParticleState st = sim::makeRandomBed(c, 0.35, 2);
  auto run = [&]() {
    DemEngine engine(c, st);
    std::vector<Frame> frames;
    for (int k = 1; k <= 10; ++k) {
      engine.advanceTo(5e-3 * k);
      frames.push_back(engine.takeFrame());
    }
    return frames;
  };
  const std::vector<Frame> a = run(), b = run();
  auto same = [](const auto& x, const auto& y) {
    using T = typename std::decay_t<decltype(x)>::value_type;
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(T)) == 0;
  };
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_TRUE(same(a[k].position, b[k].position) && same(a[k].velocity, b[k].velocity) &&
                same(a[k].spin, b[k].spin))
        << "frame " << k;
    EXPECT_TRUE(same(a[k].bottom_hits, b[k].bottom_hits)) << "frame " << k;
    EXPECT_EQ(a[k].counts.by_kind, b[k].counts.by_kind);
  }
  EXPECT_FALSE(a.back().bottom_hits.empty());
}

// ------------------------------------------------------------ benchmark

TEST(DemBenchmark, DISABLED_DefaultScene2175) {
  const SimConfig c;  // N = 2175, R = 12.5 sigma, M4 defaults
  DemEngine engine(c, sim::makeRandomBed(c, 0.35, 1));
  engine.advanceTo(0.05);  // warm-up: the loose bed falls together
  const std::uint64_t s0 = engine.steps();
  const double t0 = engine.time(), t1 = t0 + 0.25;
  const auto w0 = std::chrono::steady_clock::now();
  for (double t = t0 + 1e-3; t <= t1 + 1e-12; t += 1e-3) {
    engine.advanceTo(t);
    (void)engine.takeFrame();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double steps = static_cast<double>(engine.steps() - s0);
  std::cout << "[dem] N = " << c.particles << ", dt = " << engine.timeStep() << " s: " << steps
            << " steps in " << wall << " s wall: " << steps / wall << " steps/s, "
            << wall / (t1 - t0) << " wall s per simulated s; deepest overlap "
            << engine.maxOverlap() << " sigma, neighbour rebuilds "
            << engine.counts().by_kind[static_cast<int>(sim::EventKind::Rebuild)] << "\n";
}

TEST(DemParamsCheck, RefusesTheEventDrivenApproximations) {
  for (int which = 0; which < 3; ++which) {
    sim::MaterialParams m;
    sim::ModelApproximations a;
    if (which == 0) a.vertical_wall = true;
    if (which == 1) a.small_angle_bottom = true;
    if (which == 2) m.spin = false;
    try {
      deriveContactLaws(m, a, DemParams{});
      ADD_FAILURE() << "accepted approximation " << which;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("does not implement"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(
      deriveContactLaws(sim::MaterialParams{}, sim::ModelApproximations{}, DemParams{}));
}

}  // namespace
}  // namespace panflow::dem
