// Shared helpers for the engine tests (tests/sim): random vectors, the M2
// restitution law written out independently, frame hashing; the brute-force
// reference for the boundary root finder (model.md M3); engine runs shared by
// the fast and the slow binaries.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/core/types.hpp"
#include "panflow/sim/boundary.hpp"
#include "panflow/sim/collisions.hpp"
#include "panflow/sim/engine.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/initial.hpp"
#include "panflow/sim/kinematics.hpp"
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
inline std::uint64_t fnv1a(const void* data, std::size_t n,
                           std::uint64_t h = 1469598103934665603ull) {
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

// One ball over the bottom of a pan at rest, flat (no tilt) and centred (no
// orbit): flights are parabolas and bounces analytic.
inline SimConfig oneBallOverStaticBottom() {
  SimConfig c;
  c.particles = 1;
  c.pan.frequency = 0;
  c.pan.tilt = 0;
  c.pan.orbit_radius = 0;
  return c;
}

// That ball at rest with its centre at `centre`, spinning at `spin`.
inline ParticleState ballAtRest(const Vec3& centre, const Vec3& spin = Vec3::Zero()) {
  ParticleState st;
  st.position = {centre};
  st.velocity = {Vec3::Zero()};
  st.spin = {spin};
  return st;
}

// A small pan for quick engine runs: radius `radius_sigma` sigma, lid at 12 sigma.
inline SimConfig smallPan(long n, double radius_sigma) {
  SimConfig c;
  c.particles = n;
  c.pan.radius = radius_sigma * c.material.sigma;
  c.pan.lid_height = 12 * c.material.sigma;
  return c;
}

// ===================================================================
// Brute-force reference for the boundary root finder (model.md M3).
// ===================================================================

inline const char* boundaryName(Boundary b) {
  return b == Boundary::Bottom ? "bottom" : b == Boundary::Wall ? "wall" : "lid";
}

// The pan's kinematics and boundaries for one configuration (Boundaries keeps
// a reference to the kinematics, so both live here, not copied).
struct PanSetup {
  SimConfig cfg;
  PanKinematics kin;
  Boundaries bounds;
  CollisionRules rules;
  double tol;        // the root finder's gap tolerance (as in the engine)
  double depth_tol;  // deepest acceptable undetected penetration
  explicit PanSetup(const SimConfig& c)
      : cfg(c),
        kin(c.pan),
        bounds(kin, c.material, c.approximations, c.engine.root_tolerance * c.material.sigma),
        rules(CollisionRules::fromParams(c.material)),
        tol(c.engine.root_tolerance * c.material.sigma),
        depth_tol(4 * c.engine.root_tolerance * c.material.sigma) {}
  GapSample gapAt(Boundary b, const Ballistic& f, double t) const {
    return bounds.gap(b, kin.pose(t), f.position(t), f.velocity(t));
  }
  double sigma() const { return cfg.material.sigma; }
  double g() const { return cfg.material.gravity; }
};

struct Search {
  RootResult result;
  int giveups = 0;  // searches that stopped early (the engine's recheck events)
};

// The engine's use of the root finder: search on [t0, t1); if the search
// gives up before t1, restart from there with the flight re-based (a recheck).
inline Search searchLikeEngine(const PanSetup& s, Boundary b, const Ballistic& flight, double t0,
                               double t1) {
  Search out;
  Ballistic f = flight;
  double t = t0;
  for (int round = 0; round < 1000; ++round) {
    RootResult r = s.bounds.firstContact(b, f, t, t1);
    if (r.contact || r.time >= t1) {
      out.result = r;
      return out;
    }
    ++out.giveups;
    if (!(r.time > t)) {  // no progress: report as a failed search
      out.result = {r.time, false, -1};
      return out;
    }
    f = Ballistic{f.position(r.time), f.velocity(r.time), r.time, f.g};
    t = r.time;
  }
  out.result = {t, false, -1};
  return out;
}

struct CheckStats {
  long cases = 0, contacts = 0, bf_roots = 0, giveups = 0, failures = 0;
  long confirmed = 0;         // contacts with a brute-force sign change within one sample after
  long shallow_accepted = 0;  // a brute-force root the finder skipped as a graze within tolerance
  double max_late = 0;        // finder later than the brute-force sign change [s]
  double max_early = 0;       // finder earlier than the brute-force sign change [s]
  int max_iterations = 0;
  std::string summary() const {
    std::ostringstream o;
    o << cases << " cases, " << contacts << " contacts (" << confirmed
      << " confirmed by a sign change within one sample), " << bf_roots
      << " brute-force roots before a contact, " << giveups << " give-ups, " << shallow_accepted
      << " shallow grazes skipped, max late " << max_late << " s, max early " << max_early
      << " s, max iterations " << max_iterations;
    return o.str();
  }
};

// Compares a root search on [t0, t1] with dense sampling of the gap (>= 20000
// samples over the window, first sign change refined by bisection). Returns
// an empty string if consistent, else a diagnosis. The found contact (if any)
// is returned in `found`.
//   - a reported contact must be a contact: gap <= tol and approaching;
//   - it must be the first: no sample before it is deeper than depth_tol, and it
//     is later than the brute-force first root only across such a shallow dip;
//   - no contact reported: no sample in the window is deeper than depth_tol;
//   - `strictly_after`: the contact must come strictly after t0 (just resolved).
inline std::string checkSearch(const PanSetup& s, Boundary b, const Ballistic& flight, double t0,
                               double t1, CheckStats& st, RootResult* found = nullptr,
                               bool strictly_after = false, int samples = 20000) {
  ++st.cases;
  const Search search = searchLikeEngine(s, b, flight, t0, t1);
  const RootResult r = search.result;
  if (found) *found = r;
  st.giveups += search.giveups;
  st.max_iterations = std::max(st.max_iterations, r.iterations);
  std::ostringstream why;
  why.precision(17);
  auto describe = [&]() {
    why << " [" << boundaryName(b) << ", t0 = " << t0 << ", t1 = " << t1 << ", r0 = ("
        << flight.r0.transpose() << "), v0 = (" << flight.v0.transpose()
        << "), flight t0 = " << flight.t0 << "]";
    return why.str();
  };
  if (r.iterations < 0) {
    why << "root search made no progress at t = " << r.time;
    return describe();
  }
  const GapSample g0 = s.gapAt(b, flight, t0);
  if (g0.f < -s.depth_tol && !strictly_after) {
    why << "test case invalid: the flight starts " << -g0.f << " m beyond the boundary";
    return describe();
  }
  const double t_end = r.contact ? r.time : t1;
  if (r.contact) {
    ++st.contacts;
    const GapSample g = s.gapAt(b, flight, r.time);
    if (r.time < t0 || r.time > t1) {
      why << "contact at " << r.time << " outside the window";
      return describe();
    }
    if (strictly_after && !(r.time > t0)) {
      why << "the contact just resolved was found again at t = " << r.time;
      return describe();
    }
    if (!(g.f <= s.tol) || !(g.df < 0)) {
      why << "reported contact at " << r.time << " is not one: gap " << g.f << " m, rate " << g.df;
      return describe();
    }
  }
  // Dense sampling up to the reported contact (or the window's end).
  const double dt = (t1 - t0) / samples;
  double prev = s.gapAt(b, flight, t0).f;
  double t_prev = t0;
  double bf_root = std::numeric_limits<double>::quiet_NaN();
  double deepest = std::numeric_limits<double>::infinity();
  double t_deepest = t0;
  for (int k = 1; k <= samples; ++k) {
    const double t = k == samples ? t1 : t0 + k * dt;
    if (t > t_end) break;
    const double f = s.gapAt(b, flight, t).f;
    if (std::isnan(bf_root) && f < 0 && prev >= 0) {
      double lo = t_prev, hi = t;  // gap(lo) >= 0 > gap(hi)
      for (int i = 0; i < 200 && lo < hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (s.gapAt(b, flight, mid).f < 0 ? hi : lo) = mid;
      }
      bf_root = hi;
    }
    if (f < deepest) deepest = f, t_deepest = t;
    prev = f;
    t_prev = t;
  }
  if (!std::isnan(bf_root)) ++st.bf_roots;
  if (deepest < -s.depth_tol) {
    if (r.contact)
      why << "contact reported late at " << r.time;
    else
      why << "contact missed: no contact reported";
    why << " but the gap is " << deepest << " m (" << deepest / s.sigma()
        << " sigma) at t = " << t_deepest << "; brute-force first root " << bf_root;
    return describe();
  }
  if (!std::isnan(bf_root)) {
    if (r.contact && r.time > bf_root) st.max_late = std::max(st.max_late, r.time - bf_root);
    if (!r.contact || r.time > bf_root + 1e-12) ++st.shallow_accepted;
  }
  if (r.contact) {
    // A brute-force root just after the contact (within one sample): how early was it?
    const double f = s.gapAt(b, flight, std::min(r.time + dt, t1)).f;
    if (f < 0) {
      double lo = r.time, hi = std::min(r.time + dt, t1);
      for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (s.gapAt(b, flight, mid).f < 0 ? hi : lo) = mid;
      }
      st.max_early = std::max(st.max_early, hi - r.time);
      ++st.confirmed;
    }
  }
  return {};
}

// Random scenario for the pan of `s`: a flight starting inside the pan (half of
// them near boundary b), a random velocity up to 2 m/s (a quarter of them close
// to the pan's own velocity there), a random drive phase, and a window between
// 1/10 and 1 pan period.
struct Trajectory {
  Ballistic flight;
  double t0, t1;
};

// With an approximated boundary (ModelApproximations::vertical_wall,
// small_angle_bottom) a point placed in pan coordinates is not at the intended
// gap: move it along the boundary's normal until the gap is `intended` (Newton;
// the gap is linear or quadratic along the normal). No-op for the exact model.
inline Vec3 placeAtGap(const PanSetup& s, Boundary b, const PanPose& pose, Vec3 r,
                       double intended) {
  const bool approximated =
      b == Boundary::Wall ? s.bounds.verticalWall() : s.bounds.smallAngleBottom();
  if (!approximated) return r;
  for (int it = 0; it < 8; ++it) {
    const Vec3 n = s.bounds.inwardNormal(b, pose, r);
    const double f = s.bounds.gap(b, pose, r, Vec3::Zero()).f;
    const double h = 1e-6 * s.sigma();
    const double slope = (s.bounds.gap(b, pose, r + h * n, Vec3::Zero()).f - f) / h;
    r += (intended - f) / slope * n;
  }
  return r;
}

inline Trajectory randomTrajectory(const PanSetup& s, Boundary b, Rng& rng) {
  const double sigma = s.sigma();
  const double period = s.kin.period();
  const double t0 = s.cfg.pan.drive_start + rng.uniform(0, 1) * period;
  const PanPose pose = s.kin.pose(t0);
  const double rw = s.cfg.pan.radius - 0.5 * sigma;
  const double lid = s.cfg.pan.lid_height - 0.5 * sigma;
  const bool near = rng.uniform() < 0.6;
  double rho = rw * std::sqrt(rng.uniform());
  double z = rng.uniform(0.5 * sigma, lid);
  const double dist = sigma * std::pow(10.0, rng.uniform(-4, 0.5));  // 1e-4 .. 3 sigma
  if (near) {
    if (b == Boundary::Bottom) z = 0.5 * sigma + dist;
    if (b == Boundary::Lid) z = lid - dist;
    if (b == Boundary::Wall) rho = rw - dist;
  }
  rho = std::clamp(rho, 0.0, rw * (1 - 1e-12));
  z = std::clamp(z, 0.5 * sigma * (1 + 1e-9), lid - 0.5e-9 * sigma);
  const double th = rng.uniform(0, 2 * kPi);
  const double intended = b == Boundary::Bottom ? z - 0.5 * sigma
                          : b == Boundary::Lid  ? lid - z
                                                : (rw * rw - rho * rho) / (2 * rw);
  const Vec3 r = placeAtGap(
      s, b, pose, s.kin.toLab(pose, Vec3(rho * std::cos(th), rho * std::sin(th), z)), intended);
  Vec3 v;
  if (rng.uniform() < 0.25)
    v = PanKinematics::velocityAt(pose, r) + randomInBall(rng, rng.uniform(0.01, 0.3));
  else
    v = randomUnit(rng) * rng.uniform(0, 2.0);
  const double len = rng.uniform(0.1, 1.0) * period;
  return {Ballistic{r, v, t0, s.g()}, t0, t0 + len};
}

// A flight whose gap to boundary b has a local minimum `target` (m) at t*,
// within [t0, t1] = t* -/+ delta; false if this draw has no clean minimum.
inline bool grazingTrajectory(const PanSetup& s, Boundary b, double target, Rng& rng,
                              Trajectory& out, double& t_star) {
  const double sigma = s.sigma();
  const double period = s.kin.period();
  const double rw = s.cfg.pan.radius - 0.5 * sigma;
  const double lid = s.cfg.pan.lid_height - 0.5 * sigma;
  t_star = s.cfg.pan.drive_start + rng.uniform(0.2, 1.2) * period;
  const PanPose pose = s.kin.pose(t_star);
  const double th = rng.uniform(0, 2 * kPi);
  Vec3 pan;
  if (b == Boundary::Wall) {
    const double rho = std::sqrt(rw * rw - 2 * rw * target);
    pan = Vec3(rho * std::cos(th), rho * std::sin(th), rng.uniform(sigma, lid - sigma));
  } else {
    const double rho = (rw - sigma) * std::sqrt(rng.uniform());
    pan = Vec3(rho * std::cos(th), rho * std::sin(th),
               b == Boundary::Bottom ? 0.5 * sigma + target : lid - target);
  }
  const Vec3 r = placeAtGap(s, b, pose, s.kin.toLab(pose, pan), target);
  Vec3 v = rng.uniform() < 0.5 ? Vec3(PanKinematics::velocityAt(pose, r) + randomInBall(rng, 0.5))
                               : Vec3(randomUnit(rng) * rng.uniform(0, 2.0));
  // df is affine in v: remove the rate with the gradient (twice, for round-off).
  for (int it = 0; it < 3; ++it) {
    const double d0 = s.bounds.gap(b, pose, r, v).df;
    Vec3 grad;
    for (int a = 0; a < 3; ++a) {
      Vec3 e = Vec3::Zero();
      e[a] = 1;
      grad[a] = s.bounds.gap(b, pose, r, v + e).df - d0;
    }
    v -= d0 / grad.squaredNorm() * grad;
  }
  const Ballistic at{r, v, t_star, s.g()};
  const double h = 1e-7;
  const double curv = (s.gapAt(b, at, t_star + h).df - s.gapAt(b, at, t_star - h).df) / (2 * h);
  if (!(curv > 2.0)) return false;  // need a clear minimum
  // The window t* -/+ delta: shrink it until the constructed minimum is the only
  // candidate root (away from t* the gap stays clear of contact; higher
  // derivatives of the moving pan's gap can bring other roots within 1 ms).
  double delta = rng.uniform(0.2, 1.0) * 1e-3;
  for (int attempt = 0; attempt < 10; ++attempt, delta *= 0.5) {
    Vec3 v0 = v;
    v0.z() += s.g() * delta;
    Vec3 r0 = r - v0 * delta;
    r0.z() += 0.5 * s.g() * delta * delta;
    out = {Ballistic{r0, v0, t_star - delta, s.g()}, t_star - delta, t_star + delta};
    // Near t* the gap is ~ target + curv s^2 / 2, below 2|target| for
    // |s| < sqrt(6|target|/curv): skip twice that, but at most half the window.
    const double skip =
        std::min(std::max(0.01 * delta, 2 * std::sqrt(6 * std::abs(target) / curv)), 0.5 * delta);
    bool clean = true;
    for (int k = 0; k <= 2000 && clean; ++k) {
      const double t = out.t0 + (out.t1 - out.t0) * k / 2000;
      if (std::abs(t - t_star) < skip) continue;
      clean = s.gapAt(b, out.flight, t).f > 2 * std::abs(target);
    }
    if (clean) return true;
  }
  return false;
}

// Minimum of the gap near t* by fine sampling.
inline double minimumNear(const PanSetup& s, Boundary b, const Ballistic& f, double t_star,
                          double half_width, int n = 4001) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    const double t = t_star - half_width + 2 * half_width * k / (n - 1);
    best = std::min(best, s.gapAt(b, f, t).f);
  }
  return best;
}

// Resolves a found contact with the engine's rule (M2.2 / M2.3) and the wall
// velocity at the contact point; returns the new flight from the contact time.
inline Ballistic resolveContact(const PanSetup& s, Boundary b, const Ballistic& f, double t,
                                Vec3& spin) {
  const PanPose pose = s.kin.pose(t);
  const Vec3 r = f.position(t);
  Vec3 v = f.velocity(t);
  const Vec3 n = s.bounds.inwardNormal(b, pose, r);
  const Vec3 vw = s.bounds.surfaceVelocity(b, pose, r - 0.5 * s.sigma() * n, n);
  if (b == Boundary::Bottom)
    s.rules.bottomRule(n, vw, v);
  else
    s.rules.wall(n, vw, v, spin);
  return Ballistic{r, v, t, s.g()};
}

inline PanParams drivenPan(double f, double tilt_deg, double orbit_sigma, double alpha_deg) {
  PanParams p;
  p.frequency = f;
  p.tilt = degToRad(tilt_deg);
  p.orbit_radius = orbit_sigma * 0.0115;
  p.phase_shift = degToRad(alpha_deg);
  return p;
}

inline PanSetup* makeSetup(const PanParams& pan, const MaterialParams& material = {},
                           const ModelApproximations& approximations = {}) {
  SimConfig c;
  c.pan = pan;
  c.material = material;
  c.approximations = approximations;
  return new PanSetup(c);
}

struct Scenario {
  const char* name;
  PanParams pan;
};

inline std::vector<Scenario> scenarios() {
  return {{"default", PanParams{}},
          {"f55", drivenPan(55, 1.5, 0.5, 30)},
          {"tilt10", drivenPan(25.5, 10, 0.5, 250)},
          {"orbit2", drivenPan(25.5, 1.5, 2, 144)},
          {"all", drivenPan(55, 10, 2, 300)}};
}

// Random flights, grazing flights, and the just-resolved contacts.
inline void stressRoots(const Scenario& sc, Boundary b, int random_cases, int grazing_cases,
                        std::uint64_t seed, const ModelApproximations& approximations = {}) {
  std::unique_ptr<PanSetup> s(makeSetup(sc.pan, {}, approximations));
  Rng rng(seed);
  CheckStats random_stats, resolved_stats;
  int failures = 0;
  for (int k = 0; k < random_cases && failures < 5; ++k) {
    const Trajectory tr = randomTrajectory(*s, b, rng);
    ASSERT_GT(s->gapAt(b, tr.flight, tr.t0).f, 0);
    RootResult found;
    std::string why = checkSearch(*s, b, tr.flight, tr.t0, tr.t1, random_stats, &found);
    if (!why.empty()) {
      ADD_FAILURE() << sc.name << " random case " << k << ": " << why;
      ++failures;
      continue;
    }
    if (!found.contact) continue;
    // Resolve it and search again: the next root is strictly later and the first.
    Vec3 spin = randomInBall(rng, 50.0);
    Ballistic after = resolveContact(*s, b, tr.flight, found.time, spin);
    const double t1 = found.time + (tr.t1 - tr.t0);
    why = checkSearch(*s, b, after, found.time, t1, resolved_stats, nullptr, true);
    if (!why.empty()) {
      ADD_FAILURE() << sc.name << " resolved case " << k << ": " << why;
      ++failures;
    }
  }
  // The stress must actually stress: plenty of contacts found.
  EXPECT_GT(random_stats.contacts, random_cases / 5) << random_stats.summary();
  std::cout << "[roots] " << sc.name << " " << boundaryName(b)
            << " random: " << random_stats.summary() << "\n[roots] " << sc.name << " "
            << boundaryName(b) << " resolved: " << resolved_stats.summary() << "\n";

  // Constructed grazes: minimum gap +1e-9 sigma (no contact) and -1e-7 sigma (contact).
  int made = 0, tries = 0;
  CheckStats graze_stats;
  while (made < grazing_cases && tries < 50 * grazing_cases && failures < 5) {
    ++tries;
    const bool touch = made % 2 == 1;
    const double target = (touch ? -1e-7 : 1e-9) * s->sigma();
    Trajectory tr;
    double t_star;
    if (!grazingTrajectory(*s, b, target, rng, tr, t_star)) continue;
    ++made;
    const double fmin = minimumNear(*s, b, tr.flight, t_star, 2e-6);
    ASSERT_NEAR(fmin, target, 1e-3 * std::abs(target)) << "construction of the graze";
    RootResult found;
    const std::string why = checkSearch(*s, b, tr.flight, tr.t0, tr.t1, graze_stats, &found);
    if (!why.empty()) {
      ADD_FAILURE() << sc.name << " graze " << target / s->sigma() << " sigma: " << why;
      ++failures;
      continue;
    }
    if (touch) {
      EXPECT_TRUE(found.contact) << sc.name << " " << boundaryName(b)
                                 << ": missed a graze 1e-7 sigma deep at t* = " << t_star;
      if (found.contact) {
        EXPECT_LT(found.time, t_star);
      }
    } else {
      EXPECT_FALSE(found.contact) << sc.name << " " << boundaryName(b) << ": contact at "
                                  << found.time << " for a gap minimum of " << fmin
                                  << " m at t* = " << t_star;
    }
  }
  EXPECT_EQ(made, grazing_cases) << "could not construct the grazing flights (" << tries
                                 << " tries)";
  std::cout << "[roots] " << sc.name << " " << boundaryName(b)
            << " grazing: " << graze_stats.summary() << "\n";
}

// ===================================================================
// Engine runs shared by test_engine.cpp and slow_engine.cpp.
// ===================================================================

inline std::uint64_t collisions(const EventCounts& c) {
  return c.by_kind[static_cast<int>(EventKind::Pair)] +
         c.by_kind[static_cast<int>(EventKind::Bottom)] +
         c.by_kind[static_cast<int>(EventKind::Wall)] + c.by_kind[static_cast<int>(EventKind::Lid)];
}

struct ElasticRun {
  std::uint64_t collisions = 0;
  std::uint64_t collisions_by_kind[4] = {0, 0, 0, 0};  // pair, bottom, wall, lid
  double worst_energy_error = 0;  // |E - E0| / E0, E = kinetic (incl. rotation) + m g z
  double worst_spin_change = 0;   // max |w - w0| / (spin scale)
  double simulated_time = 0;
};

// Elastic smooth spheres (e = 1 everywhere, mu = 0, no TC model) in a static
// pan (frequency 0) under gravity: a gas of n particles with speeds ~0.5 m/s
// and random spins, run until `min_collisions` collisions.
inline ElasticRun runElasticGas(long n, double radius_sigma, std::uint64_t min_collisions,
                                std::uint64_t seed) {
  SimConfig c = smallPan(n, radius_sigma);
  c.pan.frequency = 0;
  c.material.restitution = 1;
  c.material.bottom_restitution = 1;
  c.material.wall_restitution = 1;
  c.material.friction = 0;
  c.material.tc_time = 0;
  ParticleState st = makeRandomBed(c, 0.3, seed);
  Rng rng(seed + 1000);
  const double spin_scale = 50;  // rad/s
  for (std::size_t i = 0; i < st.position.size(); ++i) {
    st.velocity[i] = randomInBall(rng, 0.7);
    st.spin[i] = randomInBall(rng, spin_scale);
  }
  const double m = c.material.mass, g = c.material.gravity;
  const double inertia = m * c.material.sigma * c.material.sigma / 10;
  auto energy = [&](const std::vector<Vec3>& r, const std::vector<Vec3>& v,
                    const std::vector<Vec3>& w) {
    double e = 0;
    for (std::size_t i = 0; i < r.size(); ++i)
      e += 0.5 * m * v[i].squaredNorm() + 0.5 * inertia * w[i].squaredNorm() + m * g * r[i].z();
    return e;
  };
  const double e0 = energy(st.position, st.velocity, st.spin);
  Engine engine(c, st);
  ElasticRun out;
  double t = 0;
  while (out.collisions < min_collisions && t < 100) {
    t += 0.01;
    engine.advanceTo(t);
    const Frame f = engine.takeFrame();
    out.worst_energy_error =
        std::max(out.worst_energy_error,
                 std::abs(energy(f.position, f.velocity, f.spin) - e0) / std::abs(e0));
    for (std::size_t i = 0; i < f.spin.size(); ++i)
      out.worst_spin_change =
          std::max(out.worst_spin_change, (f.spin[i] - st.spin[i]).norm() / spin_scale);
    out.collisions = collisions(f.counts);
    for (int k = 0; k < 4; ++k) out.collisions_by_kind[k] = f.counts.by_kind[k];
  }
  out.simulated_time = t;
  return out;
}

struct ValidRun {
  bool ok = true;
  std::string error;
  std::uint64_t collisions = 0;
  long frames = 0;
};

// Runs `c` (validate mode expected) from makeRandomBed(fill, seed) to t_end
// with frames every frame_dt; checks every frame independently of the engine:
// positions finite, inside the pan (bottom, wall, lid within the overlap
// tolerance), no overlapping pair.
inline ValidRun runValidated(const SimConfig& c, double fill, std::uint64_t seed, double t_end,
                             double frame_dt) {
  ValidRun out;
  const PanKinematics kin(c.pan);
  const Boundaries bounds(kin, c.material, c.approximations,
                          c.engine.root_tolerance * c.material.sigma);
  const double sigma = c.material.sigma;
  const double allowed = c.engine.overlap_tolerance * sigma;
  try {
    Engine engine(c, makeRandomBed(c, fill, seed));
    for (double t = frame_dt; t <= t_end + 1e-12; t += frame_dt) {
      engine.advanceTo(t);
      const Frame f = engine.takeFrame();
      ++out.frames;
      const PanPose pose = kin.pose(f.time);
      for (std::size_t i = 0; i < f.position.size(); ++i) {
        const Vec3& r = f.position[i];
        if (!std::isfinite(r.x()) || !std::isfinite(r.y()) || !std::isfinite(r.z()) ||
            !std::isfinite(f.velocity[i].norm())) {
          out.ok = false;
          out.error = "non-finite particle " + std::to_string(i) + " at t = " + std::to_string(t);
          return out;
        }
        for (int b = 0; b < (c.pan.has_lid ? 3 : 2); ++b) {
          const double gap = bounds.gap(static_cast<Boundary>(b), pose, r, f.velocity[i]).f;
          if (gap < -allowed) {
            out.ok = false;
            out.error = "particle " + std::to_string(i) + " outside the pan (boundary " +
                        std::to_string(b) + ", gap " + std::to_string(gap / sigma) +
                        " sigma) at t = " + std::to_string(t);
            return out;
          }
        }
      }
      // Pair overlaps by sorting along x (independent of the engine's grid).
      std::vector<std::size_t> order(f.position.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return f.position[a].x() < f.position[b].x();
      });
      for (std::size_t a = 0; a < order.size(); ++a)
        for (std::size_t b = a + 1; b < order.size(); ++b) {
          const Vec3& ra = f.position[order[a]];
          const Vec3& rb = f.position[order[b]];
          if (rb.x() - ra.x() >= sigma) break;
          if ((ra - rb).norm() < sigma - allowed) {
            out.ok = false;
            out.error = "particles " + std::to_string(order[a]) + " and " +
                        std::to_string(order[b]) + " overlap at t = " + std::to_string(t);
            return out;
          }
        }
      out.collisions = collisions(f.counts);
    }
  } catch (const Error& e) {
    out.ok = false;
    out.error = e.what();
  }
  return out;
}

// runValidated(c, 0.35, seed, t_end, frame_dt) stays valid with more than
// min_collisions collisions (and `frames` frames, unless -1).
inline void expectValidRun(const SimConfig& c, std::uint64_t seed, double t_end, double frame_dt,
                           std::uint64_t min_collisions, long frames = -1) {
  const ValidRun run = runValidated(c, 0.35, seed, t_end, frame_dt);
  EXPECT_TRUE(run.ok) << run.error;
  if (frames >= 0) {
    EXPECT_EQ(run.frames, frames);
  }
  EXPECT_GT(run.collisions, min_collisions);
}

}  // namespace panflow::sim::testing
