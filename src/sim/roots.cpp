#include <cmath>

#include "panflow/sim/boundary.hpp"

namespace panflow::sim {

Boundaries::Boundaries(const PanKinematics& kinematics, const MaterialParams& material,
                       double tolerance)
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
      tol_(tolerance) {}

GapSample Boundaries::gap(Boundary b, const PanPose& pose, const Vec3& r, const Vec3& v) const {
  switch (b) {
    case Boundary::Bottom: {
      // Centre height above the plane n.x = d, less sigma/2 (M1).
      return {pose.normal.dot(r) - bottom_offset_, pose.normal_rate.dot(r) + pose.normal.dot(v)};
    }
    case Boundary::Lid: {
      return {lid_offset_ - pose.normal.dot(r), -(pose.normal_rate.dot(r) + pose.normal.dot(v))};
    }
    case Boundary::Wall:
    default: {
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
  return {pose, std::hypot(flight.v0.x(), flight.v0.y()), std::hypot(flight.r0.x(), flight.r0.y())};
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
    // |f''| <= g cos(gamma) + sin(gamma) (2 w |v_h| + w^2 max|r_h|) (engine notes).
    const double rh = start.rh + vh * span;
    return g_ * cos_tilt_ + sin_tilt_ * (2 * w * vh + w * w * rh);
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
  const double q_acc = g_ * sin_tilt_ + orbit_ * w * w + 2 * ws * p_rate +
                       (2 * w * ws + 2 * ws * ws) * p_max;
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

Vec3 Boundaries::inwardNormal(Boundary b, const PanPose& pose, const Vec3& r) const {
  switch (b) {
    case Boundary::Bottom:
      return pose.normal;
    case Boundary::Lid:
      return -pose.normal;
    case Boundary::Wall:
    default: {
      const Vec3 p = r - pose.centre;
      const Vec3 q = p - p.dot(pose.normal) * pose.normal;
      return -q.normalized();
    }
  }
}

}  // namespace panflow::sim
