// Rigid-body motion of the pan (model.md M1).
#pragma once

#include <Eigen/Core>

#include "panflow/core/types.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim {

// The pan's pose and velocities at one instant.
struct PanPose {
  double time = 0;
  Vec3 centre = Vec3::Zero();            // C, centre of the bottom
  Vec3 centre_velocity = Vec3::Zero();   // dC/dt
  Vec3 normal = Vec3::UnitZ();           // n, bottom normal (points into the pan)
  Vec3 normal_rate = Vec3::Zero();       // dn/dt = omega z x n
  Vec3 angular_velocity = Vec3::Zero();  // Omega = omega (z - n)
  double phi = 0;                        // precession angle, omega t - alpha
  bool moving = false;                   // false while the pan rests (before drive start)
};

class PanKinematics {
 public:
  explicit PanKinematics(const PanParams& params);

  PanPose pose(double t) const;
  // Material velocity V(x, t) = C' + Omega x (x - C) of the point x fixed to the pan (M1).
  static Vec3 velocityAt(const PanPose& pose, const Vec3& x) {
    return pose.centre_velocity + pose.angular_velocity.cross(x - pose.centre);
  }
  // Orientation Q(t) = Rz(phi) Ry(gamma) Rz(-phi), Q z = n.
  Eigen::Matrix3d orientation(const PanPose& pose) const;
  // Lab point -> pan-fixed coordinates (origin C, z along n) and back.
  Vec3 toPan(const PanPose& pose, const Vec3& x) const;
  Vec3 toLab(const PanPose& pose, const Vec3& x_pan) const;

  // The bottom is the plane n(t) . x = bottomOffset() (M1 identity n.C const).
  double bottomOffset() const { return bottom_offset_; }
  double omega() const { return omega_; }
  // Pan period [s]; infinity for a static pan.
  double period() const;
  double driveTime(double t) const { return t - params_.drive_start; }
  // omega * drive time modulo 2 pi (0 before the drive starts).
  double phase(double t) const;
  const PanParams& params() const { return params_; }

 private:
  PanParams params_;
  double omega_;
  double sin_tilt_, cos_tilt_;
  double bottom_offset_;
};

}  // namespace panflow::sim
