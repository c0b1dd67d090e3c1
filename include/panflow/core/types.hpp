// Basic math types shared by every module.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace panflow {

using Vec3 = Eigen::Vector3d;

inline constexpr double kPi = 3.14159265358979323846;

inline double degToRad(double deg) {
  return deg * kPi / 180.0;
}
inline double radToDeg(double rad) {
  return rad * 180.0 / kPi;
}

}  // namespace panflow
