// Contact of a ballistic particle with the moving bottom, side wall and lid
// (model.md M1, M3): smooth gap functions of time and a conservative root
// finder that never misses the first root.
#pragma once

#include <cmath>
#include <limits>

#include "panflow/core/types.hpp"
#include "panflow/sim/kinematics.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim {

enum class Boundary : int { Bottom = 0, Wall = 1, Lid = 2 };

// Free flight under gravity from (r0, v0) at t0 (M3).
struct Ballistic {
  Vec3 r0, v0;
  double t0;
  double g;
  Vec3 position(double t) const {
    const double s = t - t0;
    Vec3 r = r0 + v0 * s;
    r.z() -= 0.5 * g * s * s;
    return r;
  }
  Vec3 velocity(double t) const {
    Vec3 v = v0;
    v.z() -= g * (t - t0);
    return v;
  }
};

// Gap (distance to contact, > 0 when free) and its time derivative.
struct GapSample {
  double f, df;
};

// Result of a root search on [t0, t1): either a contact at `time`, or no
// contact before `time` (which may be t1, or earlier if the search gave up;
// then a recheck at `time` is safe, since every step is conservative).
struct RootResult {
  double time;
  bool contact;
  int iterations;
};

// Conservative advancement (docs/model-choices.md, Numerics): from f(t) > 0 and |f''| <= M no
// root comes before the positive root of f + f' s - M s^2 / 2 = 0. A gap
// within `tol` that is approaching is a contact once it would close within
// one minimum step at its present rate (f <= -f' sqrt(2 tol / M)); a slower
// approach inside the band is advanced further (a particle whose flight tops
// out inside the band must not be reflected at its apex: it would hover
// there, reflected every minimum step). Within `tol` and receding (a graze at
// a minimum, or the contact just resolved) is stepped over by at least
// sqrt(2 tol / M), over which the gap cannot fall below -tol.
template <class GapFn>
RootResult firstContact(GapFn&& gap, double t0, double t1, double curvature_bound, double tol,
                        int max_iterations = 500) {
  const double m = std::max(curvature_bound, 1e-300);
  const double min_step = std::sqrt(2 * tol / m);
  double t = t0;
  for (int it = 0; it < max_iterations; ++it) {
    const GapSample s = gap(t);
    if (s.f <= tol && s.df < 0 && s.f <= -s.df * min_step) return {t, true, it + 1};
    const double f = std::max(s.f, 0.0);
    const double root = std::sqrt(s.df * s.df + 2 * m * f);
    // Stable forms of (df + sqrt(df^2 + 2 m f)) / m.
    double step = s.df < 0 ? 2 * f / (root - s.df) : (s.df + root) / m;
    if (s.f <= tol && s.df >= 0) step = std::max(step, min_step);
    if (t + step == t) {  // below the clock's resolution: as close as time can say
      if (s.df < 0) return {t, true, it + 1};
      step = std::max(min_step, 4 * std::numeric_limits<double>::epsilon() * std::abs(t));
    }
    t += step;
    if (t >= t1) return {t1, false, it + 1};
  }
  return {t, false, max_iterations};
}

// What the boundary searches of one prediction share, computed once (the
// searches then give bit-identical results with fewer evaluations).
struct FlightStart {
  PanPose pose;  // the pan at flight.t0
  double vh;     // horizontal speed, hypot(v0.x, v0.y)
};

// The pan's boundaries for one scene: gap functions and curvature bounds.
class Boundaries {
 public:
  Boundaries(const PanKinematics& kinematics, const MaterialParams& material,
             const ModelApproximations& approximations, double tolerance);

  GapSample gap(Boundary b, const PanPose& pose, const Vec3& r, const Vec3& v) const;
  // Upper bound of |f''| for boundary b along the flight over [t0, t0 + span].
  double curvatureBound(Boundary b, const Ballistic& flight, bool moving, double span) const;
  // The shared part of the searches of one flight; pose_at_t0 = pose(flight.t0).
  FlightStart start(const Ballistic& flight, const PanPose& pose_at_t0) const;
  // The same bound as above, with start(flight, pose(flight.t0)) given.
  double curvatureBound(Boundary b, const Ballistic& flight, bool moving, double span,
                        const FlightStart& start) const;
  // First contact of the flight with boundary b in [t0, t1).
  RootResult firstContact(Boundary b, const Ballistic& flight, double t0, double t1) const;
  // The same search from t0 = flight.t0 with start(flight, pose(t0)) given:
  // bit-identical results, fewer evaluations (no pose while the pan rests).
  RootResult firstContact(Boundary b, const Ballistic& flight, double t1,
                          const FlightStart& start) const;
  // False only if no centre within `radius` of `centre` can touch boundary b
  // at any time, in any pose of the pan (bounds over the whole drive: the
  // bottom's normal keeps its tilt, the axis passes within A_c of the z-axis).
  // A particle whose shell cannot reach a boundary skips its search.
  bool mayReach(Boundary b, const Vec3& centre, double radius) const;
  // Inward unit normal of boundary b at particle position r (M2.2, M2.3).
  Vec3 inwardNormal(Boundary b, const PanPose& pose, const Vec3& r) const;
  // Velocity of boundary b at the contact point x (M2.2, M2.3): the pan's
  // material velocity V(x, t) of M1, except where an approximation changes the
  // boundary's motion (ModelApproximations); its normal part always matches
  // the gap's rate. inward_normal is inwardNormal(b, pose, r).
  Vec3 surfaceVelocity(Boundary b, const PanPose& pose, const Vec3& x,
                       const Vec3& inward_normal) const;

  bool verticalWall() const { return vertical_wall_; }
  bool smallAngleBottom() const { return small_angle_; }

  bool hasLid() const { return has_lid_; }
  double tolerance() const { return tol_; }
  const PanKinematics& kinematics() const { return kin_; }

 private:
  const PanKinematics& kin_;
  double half_sigma_;
  double wall_radius_;  // R - sigma/2: axis distance of a touching centre
  double bottom_offset_, lid_offset_;
  bool has_lid_;
  double g_;
  double sin_tilt_, cos_tilt_;
  double omega_, orbit_;
  double tol_;
  // Approximations (MaterialParams): the small-angle normal is
  // n_a = (k n_x, k n_y, 1) with k = gamma / sin(gamma), from the exact n.
  bool vertical_wall_, small_angle_;
  double small_angle_scale_;  // k
  double small_angle_tilt_;   // gamma, |n_a'| / omega
  // Small-angle normal n_a (unnormalised); its rate is k pose.normal_rate.
  Vec3 smallAngleNormal(const PanPose& pose) const;
};

}  // namespace panflow::sim
