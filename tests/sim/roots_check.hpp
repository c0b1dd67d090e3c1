// Brute-force reference for the boundary root finder (model.md M3), shared by
// tests/sim/test_roots.cpp (fast) and tests/sim/slow_engine.cpp (stress).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "helpers.hpp"
#include "panflow/sim/boundary.hpp"
#include "panflow/sim/collisions.hpp"
#include "panflow/sim/initial.hpp"
#include "panflow/sim/kinematics.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim::testing {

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
        bounds(kin, c.material, c.engine.root_tolerance * c.material.sigma),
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
  long shallow_accepted = 0;  // a brute-force root the finder skipped as a graze within tolerance
  double max_late = 0;        // finder later than the brute-force sign change [s]
  double max_early = 0;       // finder earlier than the brute-force sign change [s]
  int max_iterations = 0;
  std::string summary() const {
    std::ostringstream o;
    o << cases << " cases, " << contacts << " contacts, " << bf_roots << " brute-force roots, "
      << giveups << " give-ups, " << shallow_accepted << " shallow grazes skipped, max late "
      << max_late << " s, max early " << max_early << " s, max iterations " << max_iterations;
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
        << flight.r0.transpose() << "), v0 = (" << flight.v0.transpose() << "), flight t0 = "
        << flight.t0 << "]";
    return why.str();
  };
  if (r.iterations < 0) {
    why << "root search made no progress at t = " << r.time;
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
    why << " but the gap is " << deepest
        << " m (" << deepest / s.sigma() << " sigma) at t = " << t_deepest
        << "; brute-force first root " << bf_root;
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
  const Vec3 r = s.kin.toLab(pose, Vec3(rho * std::cos(th), rho * std::sin(th), z));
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
  const Vec3 r = s.kin.toLab(pose, pan);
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
  const double delta = rng.uniform(0.2, 1.0) * 1e-3;
  Vec3 v0 = v;
  v0.z() += s.g() * delta;
  Vec3 r0 = r - v0 * delta;
  r0.z() += 0.5 * s.g() * delta * delta;
  out = {Ballistic{r0, v0, t_star - delta, s.g()}, t_star - delta, t_star + delta};
  // Clean: the gap is positive at the window's ends and decreasing into t*.
  return s.gapAt(b, out.flight, out.t0).f > 2 * std::abs(target) &&
         s.gapAt(b, out.flight, out.t1).f > 2 * std::abs(target);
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
  const Vec3 vw = PanKinematics::velocityAt(pose, r - 0.5 * s.sigma() * n);
  if (b == Boundary::Bottom)
    s.rules.bottomRule(n, vw, v);
  else
    s.rules.wall(n, vw, v, spin);
  return Ballistic{r, v, t, s.g()};
}

}  // namespace panflow::sim::testing
