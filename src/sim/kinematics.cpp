#include "panflow/sim/kinematics.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace panflow::sim {

PanKinematics::PanKinematics(const PanParams& params)
    : params_(params),
      omega_(2 * kPi * params.frequency),
      sin_tilt_(std::sin(params.tilt)),
      cos_tilt_(std::cos(params.tilt)),
      bottom_offset_(params.orbit_radius * std::sin(params.tilt) * std::cos(params.phase_shift)) {}

double PanKinematics::period() const {
  return omega_ > 0 ? 2 * kPi / omega_ : std::numeric_limits<double>::infinity();
}

double PanKinematics::phase(double t) const {
  const double tau = driveTime(t);
  if (tau <= 0 || omega_ == 0) return 0;  // (phase 0 at the start itself)
  double p = std::fmod(omega_ * tau, 2 * kPi);
  return p < 0 ? p + 2 * kPi : p;
}

PanPose PanKinematics::pose(double t) const {
  // M1: before the drive starts the pan rests in its pose at drive time 0.
  PanPose p;
  p.time = t;
  const double tau = driveTime(t);
  p.moving = tau >= 0 && omega_ > 0;  // at the start instant the pan already moves
  const double wt = p.moving ? omega_ * tau : 0.0;
  const double c = std::cos(wt), s = std::sin(wt);
  const double a = params_.orbit_radius;
  p.centre = Vec3(a * c, a * s, 0);
  p.phi = wt - params_.phase_shift;
  const double cp = std::cos(p.phi), sp = std::sin(p.phi);
  p.normal = Vec3(sin_tilt_ * cp, sin_tilt_ * sp, cos_tilt_);
  if (p.moving) {
    p.centre_velocity = Vec3(-a * omega_ * s, a * omega_ * c, 0);
    p.normal_rate = Vec3(-omega_ * sin_tilt_ * sp, omega_ * sin_tilt_ * cp, 0);
    p.angular_velocity = omega_ * (Vec3::UnitZ() - p.normal);
  }
  return p;
}

Eigen::Matrix3d PanKinematics::orientation(const PanPose& pose) const {
  using Eigen::AngleAxisd;
  return (AngleAxisd(pose.phi, Vec3::UnitZ()) * AngleAxisd(params_.tilt, Vec3::UnitY()) *
          AngleAxisd(-pose.phi, Vec3::UnitZ()))
      .toRotationMatrix();
}

Vec3 PanKinematics::toPan(const PanPose& pose, const Vec3& x) const {
  return orientation(pose).transpose() * (x - pose.centre);
}

Vec3 PanKinematics::toLab(const PanPose& pose, const Vec3& x_pan) const {
  return pose.centre + orientation(pose) * x_pan;
}

}  // namespace panflow::sim
