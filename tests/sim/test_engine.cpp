// The event-driven engine (model.md M3; src/sim/engine.cpp): event queues,
// neighbour lists, cell grid, exact limits, determinism, validation and failure detection.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "panflow/core/error.hpp"
#include "panflow/sim/engine.hpp"
#include "panflow/sim/event_queue.hpp"
#include "panflow/sim/initial.hpp"

namespace panflow::sim {
namespace {

using namespace panflow::sim::testing;

// ------------------------------------------------------------ event queues

template <class Queue>
void expectQueueMatchesReference() {
  constexpr std::uint32_t n = 1000;
  const double inf = std::numeric_limits<double>::infinity();
  Rng rng(41);
  std::vector<double> times(n);
  for (auto& t : times) t = rng.uniform() < 0.1 ? inf : rng.uniform(0, 1);
  Queue fast;
  ReferenceQueue ref;
  fast.reset(times);
  ref.reset(times);
  ASSERT_EQ(fast.top(), ref.top());
  for (int k = 0; k < 100000; ++k) {
    const auto i = static_cast<std::uint32_t>(rng.next() % n);
    const double u = rng.uniform();
    double t;
    if (u < 0.3)
      t = rng.uniform(0, 1);  // anywhere
    else if (u < 0.5)
      t = std::floor(rng.uniform(0, 20)) / 20;  // many exact ties
    else if (u < 0.6)
      t = fast.topTime();  // tie with the top
    else if (u < 0.7)
      t = inf;
    else if (u < 0.85)
      t = fast.topTime() + rng.uniform(0, 0.01);  // the pop-and-repredict pattern
    else
      t = times[i] + rng.uniform(-0.01, 0.01);  // small moves
    times[i] = t;
    fast.update(i, t);
    ref.update(i, t);
    ASSERT_EQ(fast.top(), ref.top()) << "update " << k;
    ASSERT_EQ(fast.topTime(), ref.topTime()) << "update " << k;
    // The top is the smallest time, ties by smallest index.
    if (k % 997 == 0) {
      std::uint32_t best = 0;
      for (std::uint32_t j = 1; j < n; ++j)
        if (times[j] < times[best]) best = j;
      ASSERT_EQ(fast.top(), best) << "update " << k;
    }
    if (k % 20000 == 19999) {  // reset in the middle
      fast.reset(times);
      ref.reset(times);
      ASSERT_EQ(fast.top(), ref.top());
    }
  }
}

TEST(EventQueue, CalendarMatchesReferenceUnderRandomUpdates) {
  expectQueueMatchesReference<CalendarQueue>();
}

// The calendar's bucket width adapts to the spread of the times: times that
// jump by many orders of magnitude (a settled bed, then a far recheck) keep
// the order exact.
TEST(EventQueue, CalendarKeepsOrderAcrossScales) {
  constexpr std::uint32_t n = 300;
  Rng rng(17);
  std::vector<double> times(n);
  for (auto& t : times) t = rng.uniform(0, 1e-6);
  CalendarQueue cal;
  ReferenceQueue ref;
  cal.reset(times);
  ref.reset(times);
  for (int k = 0; k < 60000; ++k) {
    const std::uint32_t i = cal.top();
    ASSERT_EQ(i, ref.top()) << "pop " << k;
    const double now = cal.topTime();
    const double scale = std::pow(10.0, rng.uniform(-9, 3));  // 1 ns .. 1000 s ahead
    const double t = rng.uniform() < 0.05 ? std::numeric_limits<double>::infinity()
                                          : now + scale * rng.uniform();
    cal.update(i, t);
    ref.update(i, t);
    if (k % 50 == 0) {  // and an unrelated particle moves earlier or later
      const auto j = static_cast<std::uint32_t>(rng.next() % n);
      const double tj = now + 1e-7 * rng.uniform();
      cal.update(j, tj);
      ref.update(j, tj);
    }
  }
}

TEST(EventQueue, EngineWithReferenceQueueGivesBitIdenticalFrames) {
  SimConfig c = smallPan(400, 8);
  const ParticleState init = makeRandomBed(c, 0.35, 3);
  SimConfig r = c;
  r.engine.reference_queue = true;
  Engine a(c, init), b(r, init);
  for (double t : {0.01, 0.02, 0.03}) {
    a.advanceTo(t);
    b.advanceTo(t);
    const Frame fa = a.takeFrame(), fb = b.takeFrame();
    EXPECT_TRUE(bitIdentical(fa.position, fb.position)) << "t = " << t;
    EXPECT_TRUE(bitIdentical(fa.velocity, fb.velocity)) << "t = " << t;
    EXPECT_TRUE(bitIdentical(fa.spin, fb.spin)) << "t = " << t;
    EXPECT_EQ(fa.counts.by_kind, fb.counts.by_kind);
    EXPECT_EQ(fa.counts.stale, fb.counts.stale);
  }
  EXPECT_GT(a.counts().by_kind[static_cast<int>(EventKind::Pair)], 1000u);
}

// ------------------------------------------------------------- cell grid

// Neighbour lists against the all-pairs oracle, with the lists' own
// capacity and with a capacity so small that most lists overflow (those
// particles search the grid cells instead).
void expectListsMatchAllPairs(long capacity, bool validate) {
  SimConfig c = smallPan(200, 6);
  c.engine.neighbour_capacity = capacity;
  c.engine.validate = validate;  // also checks every list is complete after each frame
  const ParticleState init = makeRandomBed(c, 0.35, 4);
  SimConfig all = c;
  all.engine.all_pairs = true;
  Engine a(c, init), b(all, init);
  for (double t : {0.02, 0.05, 0.1}) {
    a.advanceTo(t);
    b.advanceTo(t);
    const Frame fa = a.takeFrame(), fb = b.takeFrame();
    // Collisions and shell exits agree one for one. Rechecks (and stale
    // pops) may not: a far pair prediction that goes stale re-predicts the
    // particle at another time than the lists' horizon recheck would.
    for (EventKind k :
         {EventKind::Pair, EventKind::Bottom, EventKind::Wall, EventKind::Lid, EventKind::Rebuild})
      EXPECT_EQ(fa.counts.by_kind[static_cast<int>(k)], fb.counts.by_kind[static_cast<int>(k)])
          << eventKindName(k) << " at t = " << t << ", capacity " << capacity;
    double worst = 0;
    for (std::size_t i = 0; i < fa.position.size(); ++i)
      worst = std::max(worst, (fa.position[i] - fb.position[i]).norm());
    EXPECT_LE(worst, 1e-9 * c.material.sigma) << "t = " << t << ", capacity " << capacity;
  }
  EXPECT_GT(a.counts().by_kind[static_cast<int>(EventKind::Pair)], 1000u);
  EXPECT_GT(a.counts().by_kind[static_cast<int>(EventKind::Rebuild)], 300u);
}

TEST(NeighbourLists, MatchAllPairs) {
  expectListsMatchAllPairs(SimConfig{}.engine.neighbour_capacity, false);
}

TEST(NeighbourLists, OverflowingListsMatchAllPairs) {
  expectListsMatchAllPairs(3, true);
}

// 16-bit neighbour indices name up to 65535 particles; beyond that, and when
// asked, the lists hold 32-bit ones.
TEST(NeighbourLists, IndexWidthFollowsTheParticleCount) {
  EXPECT_FALSE(Engine::needsWideIndices(2175));
  EXPECT_FALSE(Engine::needsWideIndices(65535));
  EXPECT_TRUE(Engine::needsWideIndices(65536));
  SimConfig c = smallPan(50, 6);
  const ParticleState init = makeRandomBed(c, 0.35, 1);
  EXPECT_FALSE(Engine(c, init).wideNeighbourIndices());
  EXPECT_TRUE(Engine(c, init, 0, NeighbourIndices::Wide).wideNeighbourIndices());
}

// The wide lists (as for N > 65535) give the same trajectories to the bit,
// driven and with lists that overflow to the cell search.
TEST(NeighbourLists, WideIndicesGiveBitIdenticalFrames) {
  for (long capacity : {SimConfig{}.engine.neighbour_capacity, 3L}) {
    SimConfig c = smallPan(400, 8);
    c.engine.neighbour_capacity = capacity;
    c.pan.drive_start = 0.01;
    const ParticleState init = makeRandomBed(c, 0.35, 3);
    Engine a(c, init), b(c, init, 0, NeighbourIndices::Wide);
    ASSERT_FALSE(a.wideNeighbourIndices());
    ASSERT_TRUE(b.wideNeighbourIndices());
    for (double t : {0.01, 0.02, 0.03}) {
      a.advanceTo(t);
      b.advanceTo(t);
      const Frame fa = a.takeFrame(), fb = b.takeFrame();
      EXPECT_TRUE(bitIdentical(fa.position, fb.position))
          << "t = " << t << ", capacity " << capacity;
      EXPECT_TRUE(bitIdentical(fa.velocity, fb.velocity))
          << "t = " << t << ", capacity " << capacity;
      EXPECT_TRUE(bitIdentical(fa.spin, fb.spin)) << "t = " << t << ", capacity " << capacity;
      EXPECT_EQ(fa.counts.by_kind, fb.counts.by_kind);
      EXPECT_EQ(fa.counts.stale, fb.counts.stale);
    }
    EXPECT_GT(a.counts().by_kind[static_cast<int>(EventKind::Rebuild)], 300u);
  }
}

TEST(NeighbourLists, ShellFactorMustExceedOne) {
  SimConfig c = smallPan(50, 6);
  c.engine.neighbour_shell = 1.0;
  EXPECT_THROW(Engine(c, makeRandomBed(c, 0.35, 1)), Error);
}

TEST(CellGrid, CoversThePanAndLocates) {
  for (const PanParams& pan : {PanParams{}, [] {
                                 PanParams p;
                                 p.tilt = degToRad(10);
                                 p.orbit_radius = 2 * 0.0115;
                                 p.has_lid = false;
                                 return p;
                               }()}) {
    const MaterialParams m;
    const CellGrid g = CellGrid::forPan(pan, m, 1.0);
    for (int a = 0; a < 3; ++a) EXPECT_GE(g.size[a], m.sigma * (1 - 1e-12));
    const PanKinematics kin(pan);
    Rng rng(43);
    const double rw = pan.radius - 0.5 * m.sigma;
    const double top = (pan.has_lid ? pan.lid_height : 20 * m.sigma) - 0.5 * m.sigma;
    for (int k = 0; k < 20000; ++k) {
      // Any centre inside the pan at any time is inside the grid.
      const PanPose pose = kin.pose(rng.uniform(0, 1));
      const double rho = rw * std::sqrt(rng.uniform()), th = rng.uniform(0, 2 * kPi);
      const Vec3 x = kin.toLab(
          pose, Vec3(rho * std::cos(th), rho * std::sin(th), rng.uniform(0.5 * m.sigma, top)));
      int c[3];
      ASSERT_TRUE(g.locate(x, c)) << x.transpose();
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(x[a], g.origin[a] + c[a] * g.size[a] - 1e-15);
        EXPECT_LE(x[a], g.origin[a] + (c[a] + 1) * g.size[a] + 1e-15);
      }
    }
    int c[3];
    EXPECT_FALSE(g.locate(Vec3(10 * pan.radius, 0, 0.05), c));
    EXPECT_EQ(g.open_top, !pan.has_lid);
    if (g.open_top) {
      EXPECT_TRUE(g.locate(Vec3(0, 0, 100.0), c));
    }
  }
}

// --------------------------------------------------------- exact limits

TEST(ExactLimits, ElasticSmoothSpheresConserveEnergyInAStaticPan) {
  const ElasticRun run = runElasticGas(300, 8, 100000, 51);
  std::cout << "[elastic] " << run.collisions << " collisions in " << run.simulated_time
            << " s: worst relative energy error " << run.worst_energy_error
            << ", worst relative spin change " << run.worst_spin_change << "\n";
  EXPECT_GE(run.collisions, 100000u);
  EXPECT_LE(run.worst_energy_error, 1e-10) << "relative to the total energy";
  EXPECT_LE(run.worst_spin_change, 1e-9) << "relative to the spin scale (mu = 0)";
  EXPECT_GT(run.collisions_by_kind[0], 10000u);  // pair
  EXPECT_GT(run.collisions_by_kind[1], 1000u);   // bottom
  EXPECT_GT(run.collisions_by_kind[2], 100u);    // wall
}

// A single ball dropped from h0 on a static flat bottom (M2.3 with e(v) of M2):
// apex heights h_{k+1} = e(v_k)^2 h_k, v_k = sqrt(2 g h_k).
TEST(ExactLimits, DroppedBallApexHeights) {
  SimConfig c = oneBallOverStaticBottom();
  c.material.tc_time = 0;
  c.material.friction = 0;
  c.engine.record_bottom_hits = true;
  const double sigma = c.material.sigma, g = c.material.gravity, m = c.material.mass;
  const double h0 = 5 * sigma;
  Engine e(c, ballAtRest(Vec3(0.001, -0.002, 0.5 * sigma + h0), Vec3(3, -2, 1)));
  double h = h0, t_impact = std::sqrt(2 * h0 / g);
  int fast_bounces = 0, slow_bounces = 0;
  for (int k = 1; k <= 12; ++k) {
    const double v = std::sqrt(2 * g * h);
    const double eps = modelRestitution(c.material.bottom_restitution, g, sigma, v);
    (v >= std::sqrt(g * sigma) ? fast_bounces : slow_bounces)++;
    const double t_apex = t_impact + eps * v / g;
    e.advanceTo(t_apex);
    const Frame f = e.takeFrame();
    // The recorded bottom hit (model.md M5 pressure): time, pan coordinates of
    // the contact point, momentum change m (1 + e) v along the normal.
    ASSERT_EQ(f.bottom_hits.size(), 1u) << "apex " << k;
    EXPECT_NEAR(f.bottom_hits[0].time, t_impact, 1e-12);
    EXPECT_NEAR(f.bottom_hits[0].x, 0.001, 1e-15);
    EXPECT_NEAR(f.bottom_hits[0].y, -0.002, 1e-15);
    EXPECT_NEAR(f.bottom_hits[0].impulse, m * (1 + eps) * v, 1e-9 * m * v);
    h = eps * eps * h;
    t_impact += 2 * eps * v / g;
    EXPECT_NEAR(f.position[0].z() - 0.5 * sigma, h, 1e-9 * h) << "apex " << k;
    EXPECT_NEAR(f.velocity[0].z(), 0.0, 1e-9 * v) << "apex " << k;
    EXPECT_NEAR(f.position[0].x(), 0.001, 1e-15);
    EXPECT_EQ(f.spin[0], Vec3(3, -2, 1));  // the bottom rule leaves spin alone
    EXPECT_EQ(f.counts.by_kind[static_cast<int>(EventKind::Bottom)], static_cast<std::uint64_t>(k));
  }
  EXPECT_GE(fast_bounces, 3);
  EXPECT_GE(slow_bounces, 3);
}

// The TC model (tc_time > 0) is what stops a ball settling on a static bottom
// from a Zeno cascade: with e(v) = 1 - B v^(3/4) alone, v_{k+1} = e(v_k) v_k
// gives v_k ~ k^(-4/3), whose bounce times 2 v_k / g have a finite sum.
TEST(ExactLimits, DroppedBallSettlesWithTheTcModel) {
  SimConfig c = oneBallOverStaticBottom();
  c.engine.storm_events = 2000;
  const double sigma = c.material.sigma;
  const ParticleState st = ballAtRest(Vec3(0, 0, 0.5 * sigma + 2 * sigma));
  {
    Engine e(c, st);
    EXPECT_NO_THROW(e.advanceTo(1.5));
    const Frame f = e.takeFrame();
    EXPECT_NEAR(f.position[0].z(), 0.5 * sigma, 1e-6 * sigma);  // resting on the bottom
    EXPECT_GE(f.position[0].z(), 0.5 * sigma - 1e-12 * sigma);
    EXPECT_LT(std::abs(f.velocity[0].z()), 1e-2);
  }
  // Without it the same drop ends in an event storm at the bottom.
  c.material.tc_time = 0;
  Engine e(c, st);
  try {
    e.advanceTo(3.0);
    ADD_FAILURE() << "no event storm without the TC model";
  } catch (const PhysicsError& err) {
    EXPECT_EQ(err.kind(), FailureKind::Storm);
    EXPECT_NE(std::string(err.what()).find("bottom"), std::string::npos) << err.what();
  }
}

// One ball in the driven pan, with friction and spin: the engine against a
// reference loop built only from Boundaries::firstContact, PanKinematics and
// CollisionRules (the contact point, wall velocity and rule per boundary as in
// model.md M2.2, M2.3). Checks the engine's use of pose, normal, contact point
// and wall velocity at every boundary collision.
TEST(ExactLimits, SingleBallMatchesReferenceLoop) {
  for (int variant = 0; variant < 2; ++variant) {
    SimConfig c;
    c.particles = 1;
    c.material.tc_time = 0;
    if (variant == 1) {
      c.pan.frequency = 55;
      c.pan.tilt = degToRad(10);
      c.pan.orbit_radius = 2 * c.material.sigma;
      c.pan.lid_height = 4 * c.material.sigma;
    }
    const PanSetup s(c);
    const double sigma = c.material.sigma;
    ParticleState st;
    const PanPose p0 = s.kin.pose(0);
    st.position = {s.kin.toLab(p0, Vec3(0.08, 0.03, 2.5 * sigma))};
    st.velocity = {Vec3(1.2, 0.7, 0.3)};
    st.spin = {Vec3(20, -35, 60)};
    Engine engine(c, st);
    // Reference loop.
    struct Hit {
      double t;
      Boundary b;
    };
    std::vector<Hit> hits;
    Ballistic f{st.position[0], st.velocity[0], 0.0, c.material.gravity};
    Vec3 w = st.spin[0];
    const double horizon = c.engine.horizon_fraction * s.kin.period();
    double t = 0;
    std::vector<std::pair<double, Ballistic>> flights;  // flight valid from its t0
    std::vector<Vec3> spins;
    flights.push_back({0.0, f});
    spins.push_back(w);
    // Round-off differences grow by ~x10 per bounce (a ball on a vibrating
    // plate is chaotic): compare the first 9 flights only.
    while (hits.size() < 9) {
      double best = t + horizon;
      int which = -1;
      for (int b = 0; b < 3; ++b) {
        const RootResult r = s.bounds.firstContact(static_cast<Boundary>(b), f, t, best);
        if (r.contact)
          best = r.time, which = b;
        else
          best = std::min(best, r.time);
      }
      if (which < 0) {  // recheck: re-base the flight
        f = Ballistic{f.position(best), f.velocity(best), best, f.g};
        t = best;
        continue;
      }
      f = resolveContact(s, static_cast<Boundary>(which), f, best, w);
      t = best;
      hits.push_back({best, static_cast<Boundary>(which)});
      flights.push_back({best, f});
      spins.push_back(w);
    }
    int kinds[3] = {0, 0, 0};
    for (const Hit& h : hits) ++kinds[static_cast<int>(h.b)];
    EXPECT_GE(kinds[0], 2) << "variant " << variant;
    EXPECT_GE(kinds[1], 2) << "variant " << variant;
    if (variant == 1) {
      EXPECT_GE(kinds[2], 2);
    }
    for (std::size_t k = 0; k + 1 < flights.size(); ++k) {
      const double tm = 0.5 * (flights[k].first + flights[k + 1].first);
      engine.advanceTo(tm);
      const Frame fr = engine.takeFrame();
      const Ballistic& ref = flights[k].second;
      EXPECT_LE((fr.position[0] - ref.position(tm)).norm(), 1e-11) << "after hit " << k;
      EXPECT_LE((fr.velocity[0] - ref.velocity(tm)).norm(), 1e-9) << "after hit " << k;
      EXPECT_LE((fr.spin[0] - spins[k]).norm(), 1e-7) << "after hit " << k;
      const std::uint64_t n_hits = fr.counts.by_kind[static_cast<int>(EventKind::Bottom)] +
                                   fr.counts.by_kind[static_cast<int>(EventKind::Wall)] +
                                   fr.counts.by_kind[static_cast<int>(EventKind::Lid)];
      EXPECT_EQ(n_hits, k) << "variant " << variant;
    }
  }
}

// ----------------------------------------------------------- determinism

TEST(Determinism, SameSeedSameHashOtherSeedOtherHash) {
  SimConfig c = smallPan(500, 8);
  auto run = [&](std::uint64_t seed) {
    Engine e(c, makeRandomBed(c, 0.35, seed));
    e.advanceTo(0.03);
    return hashFrame(e.takeFrame());
  };
  const auto h1 = run(7), h2 = run(7), h3 = run(8);
  EXPECT_EQ(h1, h2);
  EXPECT_NE(h1, h3);
  // The bed itself is deterministic, and differs between seeds.
  const ParticleState a = makeRandomBed(c, 0.35, 7), b = makeRandomBed(c, 0.35, 7),
                      d = makeRandomBed(c, 0.35, 8);
  EXPECT_TRUE(bitIdentical(a.position, b.position));
  EXPECT_FALSE(bitIdentical(a.position, d.position));
}

// ------------------------------------------------------------ validation

TEST(Validation, ShortDrivenRunStaysValid) {
  SimConfig c = smallPan(600, 8);
  c.engine.validate = true;
  c.pan.drive_start = 0.03;
  expectValidRun(c, 1, 0.25, 0.005, 20000u, 50);
}

// The brief's default scene: SimConfig defaults (N = 2175), makeRandomBed
// seed 1 at fill 0.35, drive from 0.05 s, validated to 0.15 s.
TEST(Validation, DefaultDrivenBedStaysValid) {
  SimConfig c;
  c.pan.drive_start = 0.05;
  c.engine.validate = true;
  expectValidRun(c, 1, 0.15, 0.005, 100000u, 30);
}

// Stressed drives at engine level: f = 55 Hz with tilt 10 deg and orbit 2 sigma;
// and the gas-like state without a lid (open-top cell grid).
TEST(Validation, StressedDrivesStayValid) {
  SimConfig c = smallPan(300, 8);
  c.engine.validate = true;
  c.pan.frequency = 55;
  c.pan.tilt = degToRad(10);
  c.pan.orbit_radius = 2 * c.material.sigma;
  expectValidRun(c, 2, 0.3, 0.01, 10000u);
  c = smallPan(300, 8);
  c.engine.validate = true;
  c.pan.frequency = 55;
  c.pan.has_lid = false;
  expectValidRun(c, 3, 0.3, 0.01, 5000u);
}

// ----------------------------------------------------- failure detection

ParticleState sparseState(int n) {
  ParticleState st;
  for (int i = 0; i < n; ++i) {
    st.position.emplace_back(0.02 * (i % 4) - 0.03, 0.02 * (i / 4) - 0.03, 0.02);
    st.velocity.emplace_back(0.1, 0, 0);
    st.spin.emplace_back(Vec3::Zero());
  }
  return st;
}

PhysicsError expectPhysicsError(const SimConfig& c, const ParticleState& st, double until,
                                FailureKind kind) {
  try {
    Engine e(c, st);
    e.advanceTo(until);
  } catch (const PhysicsError& err) {
    EXPECT_EQ(err.kind(), kind) << err.what();
    return err;
  }
  ADD_FAILURE() << "no PhysicsError (expected kind " << nameOf(kind) << ")";
  return PhysicsError(FailureKind::Failed, -1, 0, "");
}

TEST(FailureDetection, Overlap) {
  SimConfig c;
  ParticleState st = sparseState(10);
  st.position[7] = st.position[3] + Vec3(0.6, 0.8, 0) * 0.9 * c.material.sigma;
  const PhysicsError e = expectPhysicsError(c, st, 0.01, FailureKind::Overlap);
  EXPECT_NE(std::string(e.what()).find("particles 3 and 7"), std::string::npos) << e.what();
  EXPECT_EQ(e.particle(), 3);
  // Touching within the tolerance is fine.
  st.position[7] = st.position[3] + Vec3(0.6, 0.8, 0) * (1 - 1e-8) * c.material.sigma;
  EXPECT_NO_THROW(Engine(c, st));
}

TEST(FailureDetection, Escape) {
  SimConfig c;
  const double sigma = c.material.sigma;
  {
    ParticleState st = sparseState(6);
    st.position[5] = Vec3(c.pan.radius + c.pan.orbit_radius, 0, 0.05);  // beyond the side wall
    const PhysicsError e = expectPhysicsError(c, st, 0.01, FailureKind::Escape);
    EXPECT_EQ(e.particle(), 5);
    EXPECT_NE(std::string(e.what()).find("side wall"), std::string::npos) << e.what();
  }
  {
    ParticleState st = sparseState(6);
    st.position[2].z() = -0.5 * sigma;  // below the bottom
    const PhysicsError e = expectPhysicsError(c, st, 0.01, FailureKind::Escape);
    EXPECT_EQ(e.particle(), 2);
    EXPECT_NE(std::string(e.what()).find("bottom"), std::string::npos) << e.what();
  }
  {
    ParticleState st = sparseState(6);
    st.position[4] = Vec3(5.0, 0, 0.05);  // far outside the pan's reach
    const PhysicsError e = expectPhysicsError(c, st, 0.01, FailureKind::Escape);
    EXPECT_EQ(e.particle(), 4);
  }
}

TEST(FailureDetection, NaN) {
  SimConfig c;
  ParticleState st = sparseState(6);
  st.velocity[1] = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  PhysicsError e = expectPhysicsError(c, st, 0.01, FailureKind::Nan);
  EXPECT_EQ(e.particle(), 1);
  st = sparseState(6);
  st.spin[3] = Vec3(0, std::numeric_limits<double>::infinity(), 0);
  e = expectPhysicsError(c, st, 0.01, FailureKind::Nan);
  EXPECT_EQ(e.particle(), 3);
}

// A non-finite position is a "nan" failure like a non-finite velocity
// (regression: the cell grid used to be built first, casting floor(NaN) to int,
// which is undefined behaviour and came out as an "escape").
TEST(FailureDetection, NaNPosition) {
  SimConfig c;
  ParticleState st = sparseState(6);
  st.position[2] = Vec3(0.01, std::numeric_limits<double>::quiet_NaN(), 0.02);
  const PhysicsError e = expectPhysicsError(c, st, 0.01, FailureKind::Nan);
  EXPECT_EQ(e.particle(), 2);
}

TEST(Engine, AdvanceBackwardsIsAnError) {
  SimConfig c;
  Engine e(c, sparseState(4));
  e.advanceTo(0.01);
  EXPECT_NEAR(e.time(), 0.01, 0);
  EXPECT_THROW(e.advanceTo(0.005), Error);
  EXPECT_NO_THROW(e.advanceTo(0.01));
}

TEST(FailureDetection, InelasticCollapseStorm) {
  SimConfig c = smallPan(400, 8);
  c.pan.frequency = 0;
  c.material.tc_time = 0;
  c.material.velocity_dependent_restitution = false;
  c.engine.storm_events = 2000;
  const ParticleState st = makeRandomBed(c, 0.45, 5);
  const PhysicsError e = expectPhysicsError(c, st, 5.0, FailureKind::Storm);
  const std::string what = e.what();
  EXPECT_TRUE(what.find("inelastic collapse") != std::string::npos ||
              what.find("bottom") != std::string::npos)
      << what;
  // The window's packed counts: the run stops at the first event over the limit.
  EXPECT_NE(what.find("took part in 2001 collisions"), std::string::npos) << what;
  EXPECT_GE(e.particle(), 0);
  EXPECT_LT(e.particle(), 400);
  // (the safety-net run below covers the same span of time)
  EXPECT_LT(e.time(), 0.15);
}

// The storm window's counts hold 17 bits each: a larger limit is refused.
TEST(FailureDetection, StormLimitBeyondTheCountsIsRefused) {
  SimConfig c = smallPan(50, 6);
  const ParticleState st = makeRandomBed(c, 0.35, 1);
  c.engine.storm_events = Engine::kMaxStormEvents;
  EXPECT_NO_THROW(Engine(c, st));
  c.engine.storm_events = Engine::kMaxStormEvents + 1;
  EXPECT_THROW(Engine(c, st), Error);
}

// The storm window keeps every collision within storm_window of its first
// and none later than storm_window * (1 + 1 / 2048) (its start is kept in
// ticks of a 2048th of the window, modulo four windows). An elastic ball
// bouncing on the static bottom every T: a window of 3.01 T holds four
// bounces, one of 2.99 T three, over 40 bounces (the ticks wrap ten times);
// one of 0.9 T holds one bounce each.
TEST(FailureDetection, StormWindowHoldsTheCollisionsWithinIt) {
  SimConfig c = oneBallOverStaticBottom();
  c.material.tc_time = 0;
  c.material.friction = 0;
  c.material.bottom_restitution = 1;
  c.material.velocity_dependent_restitution = false;
  const double sigma = c.material.sigma, g = c.material.gravity;
  const double h0 = 5 * sigma;
  const double period = 2 * std::sqrt(2 * h0 / g);
  const ParticleState st = ballAtRest(Vec3(0, 0, 0.5 * sigma + h0));
  const double end = 40.75 * period;  // 41 bounces, the last at 40.5 T
  auto bounces = [&](double window, long limit) {
    c.engine.storm_window = window * period;
    c.engine.storm_events = limit;
    Engine e(c, st);
    e.advanceTo(end);
    return e.counts().by_kind[static_cast<int>(EventKind::Bottom)];
  };
  EXPECT_EQ(bounces(3.01, 4), 41u);
  EXPECT_EQ(bounces(2.99, 3), 41u);
  EXPECT_EQ(bounces(0.9, 1), 41u);
  c.engine.storm_window = 3.01 * period;
  c.engine.storm_events = 3;
  Engine e(c, st);
  try {
    e.advanceTo(end);
    ADD_FAILURE() << "no storm with four bounces in a window and a limit of three";
  } catch (const PhysicsError& err) {
    EXPECT_EQ(err.kind(), FailureKind::Storm);
    const std::string what = err.what();
    EXPECT_NE(what.find("took part in 4 collisions"), std::string::npos) << what;
    EXPECT_NE(what.find("(0 pair, 4 bottom, 0 wall/lid)"), std::string::npos) << what;
    // Stopped at the fourth bounce, t = T / 2 + 3 T.
    EXPECT_NEAR(err.time(), 3.5 * period, 1e-9 * period);
  }
  c.engine.storm_window = 2.99 * period;
  c.engine.storm_events = 2;
  Engine e2(c, st);
  EXPECT_THROW(e2.advanceTo(end), PhysicsError);
}

TEST(FailureDetection, NoStormWithTheModelsSafetyNets) {
  // The same settling bed with e(v) -> 1 (M2) and the TC model does not storm.
  SimConfig c = smallPan(400, 8);
  c.pan.frequency = 0;
  c.engine.storm_events = 2000;
  Engine e(c, makeRandomBed(c, 0.45, 5));
  EXPECT_NO_THROW(e.advanceTo(0.15));
}

}  // namespace
}  // namespace panflow::sim

namespace panflow::sim {
namespace {

// A particle sliding on the moving bottom with no normal speed relative to
// it: the TC model makes its bounces elastic, and elastic bounces keep that
// speed, so without a lower bound the hops last only the root finder's
// resolution, or (here) round-off leaves the rule seeing no approach where
// the gap saw one and the same contact recurs at the same instant: an event
// storm (25.5 Hz, 144 deg, seed 3 met one at t = 1.81 s). With the TC lift
// speed the particle hops at least tc_lift_speed off the bottom: the run
// completes, the particle never leaves the pan (validation after every
// collision), stays on the bottom (the lift pumps no energy into its hops)
// and keeps its zero spin (M2.3).
struct SlidingRun {
  std::uint64_t bottom = 0, elastic = 0;
  bool storm = false;
  double highest = 0;  // largest gap to the bottom at the frames [m]
  double spin = 0;     // largest |spin| at the frames
};

SlidingRun slideOnTheBottom(double lift_speed, double duration) {
  SimConfig c;
  c.particles = 1;
  c.material.tc_lift_speed = lift_speed;
  c.engine.validate = true;
  const PanKinematics kin(c.pan);
  const double sigma = c.material.sigma;
  // Near the centre (the bottom's normal acceleration stays below g), sitting
  // on the bottom, at rest along its normal and sliding at 5 cm/s.
  const PanPose p0 = kin.pose(0);
  const Vec3 r = kin.toLab(p0, Vec3(0.003, -0.002, 0.5 * sigma));
  const Vec3 contact = r - 0.5 * sigma * p0.normal;
  const Vec3 slip = kin.toLab(p0, Vec3(0, 0.05, 0)) - kin.toLab(p0, Vec3::Zero());
  ParticleState st{{r}, {PanKinematics::velocityAt(p0, contact) + slip}, {Vec3::Zero()}};
  Engine e(c, st);
  SlidingRun out;
  try {
    for (int k = 1; k <= std::lround(duration / 1e-4); ++k) {
      e.advanceTo(k * 1e-4);
      const Frame f = e.takeFrame();
      const Vec3 q = kin.toPan(kin.pose(f.time), f.position[0]);
      out.highest = std::max(out.highest, q.z() - 0.5 * sigma);
      out.spin = std::max(out.spin, f.spin[0].norm());
    }
  } catch (const PhysicsError& err) {
    if (err.kind() != FailureKind::Storm) throw;
    out.storm = true;
  }
  out.bottom = e.counts().by_kind[static_cast<int>(EventKind::Bottom)];
  out.elastic = e.counts().tc_elastic;
  return out;
}

TEST(RestingContact, SlidingParticleOnTheMovingBottomDoesNotStorm) {
  const double lift = MaterialParams{}.tc_lift_speed, duration = 0.08;
  const SlidingRun lifted = slideOnTheBottom(lift, duration);
  EXPECT_FALSE(lifted.storm);
  EXPECT_GT(lifted.elastic, 1000u) << "the start should put the particle in enduring contact";
  // A hop lasts at least 2 lift / a, a the normal acceleration towards the
  // bottom: below g + the bottom's own (omega^2 (A_c + r) sin(gamma)) < 25 m/s^2
  // near the centre.
  EXPECT_LT(static_cast<double>(lifted.bottom), duration / (2 * lift / 25));
  EXPECT_LT(lifted.highest, 1e-9 * MaterialParams{}.sigma);
  EXPECT_EQ(lifted.spin, 0.0);
  // Without the lift speed the same start is an event storm at the bottom.
  EXPECT_TRUE(slideOnTheBottom(0, duration).storm);
}

// The same on the side wall when it is inelastic (physics.wall_restitution <
// 1): in the resting tilted pan, a particle falling along the part of the wall
// that faces slightly upwards is pressed into it by g sin(gamma); its bounces
// shrink by the restitution until the TC model makes them elastic, and
// without the lift speed they stay that short: a storm of wall collisions.
struct WallRun {
  std::uint64_t wall = 0;
  bool storm = false;
  double pressing = 0;  // g times the upward component of the wall's inward normal [m/s^2]
};

WallRun fallAlongTheWall(double lift_speed, double duration) {
  SimConfig c;
  c.particles = 1;
  c.material.wall_restitution = 0.1;
  c.material.tc_lift_speed = lift_speed;
  c.pan.drive_start = 10;  // the pan rests in its pose at drive time 0
  c.engine.validate = true;
  const PanKinematics kin(c.pan);
  const PanPose p0 = kin.pose(0);
  const double sigma = c.material.sigma, reach = c.pan.radius - 0.5 * sigma;
  auto labDirection = [&](const Vec3& v) -> Vec3 {
    return kin.toLab(p0, v) - kin.toLab(p0, Vec3::Zero());
  };
  // The azimuth where the wall's inward normal points most upwards.
  double best = 0, up = -1;
  for (int k = 0; k < 3600; ++k) {
    const double theta = 2 * kPi * k / 3600;
    const double z = labDirection(Vec3(-std::cos(theta), -std::sin(theta), 0)).z();
    if (z > up) up = z, best = theta;
  }
  const Vec3 r = kin.toLab(p0, Vec3(reach * std::cos(best), reach * std::sin(best), 10 * sigma));
  ParticleState st{{r}, {Vec3::Zero()}, {Vec3::Zero()}};
  Engine e(c, st);
  WallRun out;
  out.pressing = c.material.gravity * up;
  try {
    e.advanceTo(duration);
  } catch (const PhysicsError& err) {
    if (err.kind() != FailureKind::Storm) throw;
    out.storm = true;
    EXPECT_NE(std::string(err.what()).find("physics.wall_restitution = 0.1"), std::string::npos)
        << err.what();
  }
  out.wall = e.counts().by_kind[static_cast<int>(EventKind::Wall)];
  return out;
}

TEST(RestingContact, ParticleOnAnInelasticSideWallDoesNotStorm) {
  const double lift = MaterialParams{}.tc_lift_speed, duration = 0.05;  // it lands at ~0.15 s
  const WallRun lifted = fallAlongTheWall(lift, duration);
  EXPECT_FALSE(lifted.storm);
  ASSERT_GT(lifted.pressing, 0.2);  // about g sin(1.5 deg)
  // A lifted hop lasts 2 lift / pressing, and at most two inelastic bounces
  // (each 10 times shorter) follow before the TC model lifts it again.
  EXPECT_GT(lifted.wall, 100u) << "the particle should stay in contact with the wall";
  EXPECT_LT(static_cast<double>(lifted.wall), 4 * duration / (2 * lift / lifted.pressing));
  // Without the lift speed the TC model's elastic hops stay as short as they
  // were when they became elastic: a hundred times the collisions (in a full
  // bed, where neighbours press too, a storm that stops the run).
  const WallRun unlifted = fallAlongTheWall(0, duration);
  EXPECT_TRUE(unlifted.storm || unlifted.wall > 20 * lifted.wall)
      << unlifted.wall << " wall collisions without the lift, " << lifted.wall << " with it";
}

}  // namespace
}  // namespace panflow::sim
