#include "panflow/sim/boundary.hpp"

#include <cmath>

namespace panflow::sim {

Boundaries::Boundaries(const PanKinematics& kinematics, const MaterialParams& material,
                       const ModelApproximations& approximations, double tolerance)
    : kin_(kinematics),
      half_sigma_(0.5 * material.sigma),
      wall_radius_(kinematics.params().radius - 0.5 * material.sigma),
      bottom_offset_(kinematics.bottomOffset() + 0.5 * material.sigma),
      lid_offset_(kinematics.bottomOffset() + kinematics.params().lid_height -
                  0.5 * material.sigma),
      has_lid_(kinematics.params().has_lid),
      g_(material.gravity),
      sin_tilt_(std::sin(kinematics.params().tilt)),
      cos_tilt_(std::cos(kinematics.params().tilt)),
      omega_(kinematics.omega()),
      orbit_(kinematics.params().orbit_radius),
      tol_(tolerance),
      vertical_wall_(approximations.vertical_wall),
      small_angle_(approximations.small_angle_bottom),
      small_angle_scale_(kinematics.params().tilt > 0
                             ? kinematics.params().tilt / std::sin(kinematics.params().tilt)
                             : 1.0),
      small_angle_tilt_(kinematics.params().tilt) {
  if (small_angle_) {
    // n_a.C = gamma A_c cos(alpha), constant like n.C (M1 identity, first order).
    const double offset = small_angle_tilt_ * orbit_ * std::cos(kinematics.params().phase_shift);
    bottom_offset_ = offset + 0.5 * material.sigma;
    lid_offset_ = offset + kinematics.params().lid_height - 0.5 * material.sigma;
  }
}

Vec3 Boundaries::smallAngleNormal(const PanPose& pose) const {
  // n_a = (gamma cos phi, gamma sin phi, 1) = (k n_x, k n_y, 1): no trigonometry.
  return {small_angle_scale_ * pose.normal.x(), small_angle_scale_ * pose.normal.y(), 1.0};
}

GapSample Boundaries::gap(Boundary b, const PanPose& pose, const Vec3& r, const Vec3& v) const {
  switch (b) {
    case Boundary::Bottom: {
      if (small_angle_) {
        // Vertical height above the small-angle bottom z_b = C_z - gamma (x - C)_h.(cos phi,
        // sin phi), less sigma/2 (n_a has z-component 1; dn_a/dt = k dn/dt).
        const Vec3 na = smallAngleNormal(pose);
        return {na.dot(r) - bottom_offset_,
                small_angle_scale_ * pose.normal_rate.dot(r) + na.dot(v)};
      }
      // Centre height above the plane n.x = d, less sigma/2 (M1).
      return {pose.normal.dot(r) - bottom_offset_, pose.normal_rate.dot(r) + pose.normal.dot(v)};
    }
    case Boundary::Lid: {
      if (small_angle_) {
        const Vec3 na = smallAngleNormal(pose);
        return {lid_offset_ - na.dot(r),
                -(small_angle_scale_ * pose.normal_rate.dot(r) + na.dot(v))};
      }
      return {lid_offset_ - pose.normal.dot(r), -(pose.normal_rate.dot(r) + pose.normal.dot(v))};
    }
    case Boundary::Wall:
    default: {
      if (vertical_wall_) {
        // The same form with rho the horizontal distance from C (vertical axis).
        const double px = r.x() - pose.centre.x(), py = r.y() - pose.centre.y();
        const double rho2 = px * px + py * py;
        const double drho2 =
            2 * (px * (v.x() - pose.centre_velocity.x()) + py * (v.y() - pose.centre_velocity.y()));
        const double inv = 0.5 / wall_radius_;
        return {(wall_radius_ * wall_radius_ - rho2) * inv, -drho2 * inv};
      }
      // (Rw^2 - rho^2) / (2 Rw), rho the distance from the tilted axis: smooth
      // everywhere and ~ Rw - rho near the wall.
      const Vec3 p = r - pose.centre;
      const Vec3 dp = v - pose.centre_velocity;
      const double pn = p.dot(pose.normal);
      const double rho2 = p.squaredNorm() - pn * pn;
      const double drho2 = 2 * p.dot(dp) - 2 * pn * (dp.dot(pose.normal) + p.dot(pose.normal_rate));
      const double inv = 0.5 / wall_radius_;
      return {(wall_radius_ * wall_radius_ - rho2) * inv, -drho2 * inv};
    }
  }
}

FlightStart Boundaries::start(const Ballistic& flight, const PanPose& pose) const {
  return {pose, std::hypot(flight.v0.x(), flight.v0.y())};
}

double Boundaries::curvatureBound(Boundary b, const Ballistic& flight, bool moving,
                                  double span) const {
  return curvatureBound(b, flight, moving, span, start(flight, kin_.pose(flight.t0)));
}

double Boundaries::curvatureBound(Boundary b, const Ballistic& flight, bool moving, double span,
                                  const FlightStart& start) const {
  const double w = moving ? omega_ : 0.0;
  const Vec3& v = flight.v0;
  const double vh = start.vh;
  if (b != Boundary::Wall) {
    // |f''| <= g cos(gamma) + sin(gamma) (2 w |v_h| + w^2 max|r_h|) (docs/model-choices.md,
    // Numerics). While the pan rests (w = 0) the r_h term is +0 whatever r_h: no hypot.
    const double rh = w != 0 ? std::hypot(flight.r0.x(), flight.r0.y()) + vh * span : 0.0;
    if (small_angle_)  // n_a: z-component 1, |n_a'| = gamma w, |n_a''| = gamma w^2
      return g_ + small_angle_tilt_ * (2 * w * vh + w * w * rh);
    return g_ * cos_tilt_ + sin_tilt_ * (2 * w * vh + w * w * rh);
  }
  if (vertical_wall_) {
    // q = (r - C)_h: q' = v_h - C', q'' = -C'' (gravity is vertical), |C''| = A_c w^2;
    // (rho^2)'' = 2|q'|^2 + 2 q.q''.
    const double q_rate = vh + orbit_ * w;
    // rho enters only with w^2: while the pan rests its term is +0 whatever rho.
    const double rho0 = w != 0 ? std::hypot(flight.r0.x() - start.pose.centre.x(),
                                            flight.r0.y() - start.pose.centre.y())
                               : 0.0;
    const double rho_max = rho0 + q_rate * span;
    return (2 * q_rate * q_rate + 2 * rho_max * orbit_ * w * w) / (2 * wall_radius_);
  }
  // q = P_n p, the part of p = r - C perpendicular to the axis; rho^2 = |q|^2,
  // (rho^2)'' = 2|q'|^2 + 2 q.q'' with q' = P_n p' + P_n' p, and
  // q'' = P_n p'' + 2 P_n' p' + P_n'' p; |P_n'| = |n'| = w sin(gamma),
  // |P_n''| <= 2 |n''| + 2 |n'|^2.
  const double ws = w * sin_tilt_;
  const double vz = std::abs(v.z()) + g_ * span;
  const double p_rate = vh + vz + orbit_ * w;  // |p'|
  const Vec3 p0 = flight.r0 - start.pose.centre;
  const double p_max = p0.norm() + p_rate * span;
  const double perp_rate = vh + vz * sin_tilt_ + orbit_ * w;  // |P_n p'|
  const double q_rate = perp_rate + ws * p_max;
  const double pn0 = p0.dot(start.pose.normal);
  const double rho0 = std::sqrt(std::max(p0.squaredNorm() - pn0 * pn0, 0.0));
  const double rho_max = rho0 + q_rate * span;
  const double q_acc =
      g_ * sin_tilt_ + orbit_ * w * w + 2 * ws * p_rate + (2 * w * ws + 2 * ws * ws) * p_max;
  return (2 * q_rate * q_rate + 2 * rho_max * q_acc) / (2 * wall_radius_);
}

RootResult Boundaries::firstContact(Boundary b, const Ballistic& flight, double t0,
                                    double t1) const {
  if (b == Boundary::Lid && !has_lid_) return {t1, false, 0};
  const bool moving = kin_.pose(t0).moving || kin_.pose(t1).moving;
  const double m = curvatureBound(b, flight, moving, t1 - flight.t0);
  auto g = [&](double t) {
    const PanPose pose = kin_.pose(t);
    return gap(b, pose, flight.position(t), flight.velocity(t));
  };
  return sim::firstContact(g, t0, t1, m, tol_);
}

RootResult Boundaries::firstContact(Boundary b, const Ballistic& flight, double t1,
                                    const FlightStart& start) const {
  if (b == Boundary::Lid && !has_lid_) return {t1, false, 0};
  const double t0 = flight.t0;
  const PanPose& pose0 = start.pose;
  // pose(t0).moving || pose(t1).moving, without evaluating pose(t1) (the same
  // test as PanKinematics::pose).
  const bool moving = pose0.moving || (kin_.driveTime(t1) >= 0 && kin_.omega() > 0);
  const double m = curvatureBound(b, flight, moving, t1 - t0, start);
  if (!moving) {
    // The resting pan's pose is the same at every t in [t0, t1) (only its
    // time stamp differs, which the gap does not read).
    auto g = [&](double t) { return gap(b, pose0, flight.position(t), flight.velocity(t)); };
    return sim::firstContact(g, t0, t1, m, tol_);
  }
  auto g = [&](double t) {
    if (t == t0) return gap(b, pose0, flight.position(t), flight.velocity(t));
    const PanPose pose = kin_.pose(t);
    return gap(b, pose, flight.position(t), flight.velocity(t));
  };
  return sim::firstContact(g, t0, t1, m, tol_);
}

bool Boundaries::mayReach(Boundary b, const Vec3& c, double radius) const {
  if (b == Boundary::Lid && !has_lid_) return false;
  // A contact needs a gap within the root tolerance; keep a margin above it
  // against the round-off of these bounds.
  const double margin = 2 * tol_ + 1e-9 * half_sigma_;
  const double ch = std::sqrt(c.x() * c.x() + c.y() * c.y());
  if (b != Boundary::Wall) {
    // n.r over all poses and all r in the ball: n_z c_z -/+ |n_h| |c_h| -/+ |n| radius.
    const double nz = small_angle_ ? 1.0 : cos_tilt_;
    const double nh = small_angle_ ? small_angle_tilt_ : sin_tilt_;
    const double nn = small_angle_ ? std::sqrt(1 + nh * nh) : 1.0;
    if (b == Boundary::Bottom) return nz * c.z() - nh * ch - nn * radius - bottom_offset_ <= margin;
    return lid_offset_ - (nz * c.z() + nh * ch + nn * radius) <= margin;
  }
  // Distance rho from the axis through C (|C| = A_c, C_z = 0) along n: with
  // p = r - C, rho = |P_n p| <= |p_h| + sin(gamma) |p| (|P_n - P_z| = sin gamma);
  // for the vertical wall rho = |p_h|.
  const double ph = ch + radius + orbit_;
  const double rho = vertical_wall_ ? ph : ph + sin_tilt_ * (c.norm() + radius + orbit_);
  if (rho >= wall_radius_) return true;
  return (wall_radius_ * wall_radius_ - rho * rho) / (2 * wall_radius_) <= margin;
}

Vec3 Boundaries::inwardNormal(Boundary b, const PanPose& pose, const Vec3& r) const {
  switch (b) {
    case Boundary::Bottom:
      return small_angle_ ? smallAngleNormal(pose).normalized() : pose.normal;
    case Boundary::Lid:
      return small_angle_ ? Vec3(-smallAngleNormal(pose).normalized()) : Vec3(-pose.normal);
    case Boundary::Wall:
    default: {
      if (vertical_wall_)
        return -Vec3(r.x() - pose.centre.x(), r.y() - pose.centre.y(), 0).normalized();
      const Vec3 p = r - pose.centre;
      const Vec3 q = p - p.dot(pose.normal) * pose.normal;
      return -q.normalized();
    }
  }
}

Vec3 Boundaries::surfaceVelocity(Boundary b, const PanPose& pose, const Vec3& x,
                                 const Vec3& inward_normal) const {
  const Vec3 material = PanKinematics::velocityAt(pose, x);  // M1
  if (b == Boundary::Wall && vertical_wall_) {
    // The vertical cylinder only translates with C: normal part C'.n_w (what
    // the gap's rate says); tangential part the pan's, so the wall still drags
    // particles up and down as in M2.2.
    const double normal = inward_normal.dot(pose.centre_velocity);
    return material + (normal - material.dot(inward_normal)) * inward_normal;
  }
  if (b != Boundary::Wall && small_angle_ && pose.moving) {
    // The small-angle planes are carried by Omega_a = w (z - n_a/|n_a|)
    // (n_a' = Omega_a x n_a), so V.n_a is the plane's own normal velocity;
    // n_a/|n_a| is the inward normal of the bottom, minus that of the lid.
    const Vec3 unit_na = b == Boundary::Bottom ? inward_normal : Vec3(-inward_normal);
    const Vec3 omega_a = omega_ * (Vec3::UnitZ() - unit_na);
    return pose.centre_velocity + omega_a.cross(x - pose.centre);
  }
  return material;
}

}  // namespace panflow::sim
