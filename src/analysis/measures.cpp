#include "panflow/analysis/measures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace panflow::analysis {

MeasureGeometry MeasureGeometry::fromConfig(const sim::SimConfig& config) {
  MeasureGeometry g;
  g.sigma = config.material.sigma;
  g.mass = config.material.mass;
  g.pan_radius = config.pan.radius;
  // M4: Phi = N pi sigma^3 / 6 / (pi R^2 H) = 0.58.
  const double phi = 0.58;
  g.bed_depth = config.particles * std::pow(g.sigma, 3) / (6 * g.pan_radius * g.pan_radius * phi);
  g.ring_radius = 0.75 * g.pan_radius;
  // The bottom plane n.x = d crosses the z axis at d / cos(gamma).
  const sim::PanKinematics kin(config.pan);
  g.ring_height = kin.bottomOffset() / std::cos(config.pan.tilt) + 0.75 * g.bed_depth;
  return g;
}

Circulation circulation(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                        const MeasureGeometry& geo) {
  Circulation c;
  const std::size_t n = position.size();
  if (n == 0) return c;
  double sum_t = 0, sum_r = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& r = position[i];
    const Vec3& v = velocity[i];
    const double d = std::hypot(r.x(), r.y());
    if (d < 1e-12) continue;  // on the axis: no direction; contributes nothing
    const Vec3 radial(r.x() / d, r.y() / d, 0);
    const Vec3 tangent(-radial.y(), radial.x(), 0);  // z x r_hat
    sum_t += v.dot(tangent) / d;
    const Vec3 a = r - (Vec3(0, 0, geo.ring_height) + geo.ring_radius * radial);
    const double an = a.norm();
    if (an < 1e-12) continue;
    sum_r += v.dot(tangent.cross(a / an)) / an;
  }
  c.omega_t = sum_t / n;
  c.omega_r = sum_r / n;
  return c;
}

InstantMeasures measure(const sim::Frame& frame, const MeasureGeometry& geo,
                        const sim::PanKinematics& kin) {
  InstantMeasures m;
  const Circulation c = circulation(frame.position, frame.velocity, geo);
  m.omega_t = c.omega_t;
  m.omega_r = c.omega_r;
  const sim::PanPose pose = kin.pose(frame.time);
  const double d = kin.bottomOffset();
  const double inertia = geo.mass * geo.sigma * geo.sigma / 10;
  double height_sum = 0, height_max = -1e300;
  for (std::size_t i = 0; i < frame.position.size(); ++i) {
    m.ke_trans += 0.5 * geo.mass * frame.velocity[i].squaredNorm();
    m.ke_rot += 0.5 * inertia * frame.spin[i].squaredNorm();
    const double h = pose.normal.dot(frame.position[i]) - d;
    height_sum += h;
    height_max = std::max(height_max, h);
  }
  if (!frame.position.empty()) {
    m.com_height = height_sum / frame.position.size();
    m.max_height = height_max;
  }
  return m;
}

BedStatistics bedStatistics(const sim::Frame& frame, const MeasureGeometry& geo,
                            const sim::PanKinematics& kin) {
  BedStatistics b;
  const std::size_t n = frame.position.size();
  if (n == 0) return b;
  const sim::PanPose pose = kin.pose(frame.time);
  const double d = kin.bottomOffset();
  double sum = 0, sum2 = 0;
  std::size_t far = 0;
  for (const Vec3& r : frame.position) {
    const double h = pose.normal.dot(r) - d;
    sum += h, sum2 += h * h;
    if (h > 2 * geo.bed_depth) ++far;
  }
  b.com_height = sum / n;
  b.height_spread = std::sqrt(std::max(sum2 / n - b.com_height * b.com_height, 0.0));
  b.far_fraction = static_cast<double>(far) / n;

  // Particles sorted by their cube's key, so each cube is one run of the
  // sorted list (cheaper than a map, and the order is fixed by the keys).
  const double edge = 2 * geo.sigma;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& r = frame.position[i];
    auto cell = [&](double x) { return static_cast<std::uint64_t>(std::floor(x / edge) + (1 << 20)) & 0x1fffff; };
    keyed[i] = {(cell(r.x()) << 42) | (cell(r.y()) << 21) | cell(r.z()), static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  double fluctuation = 0;
  std::size_t counted = 0;
  for (std::size_t first = 0; first < n;) {
    std::size_t last = first;
    Vec3 sum = Vec3::Zero();
    while (last < n && keyed[last].first == keyed[first].first) sum += frame.velocity[keyed[last++].second];
    const std::size_t count = last - first;
    if (count >= 2) {
      const Vec3 mean = sum / static_cast<double>(count);
      for (std::size_t k = first; k < last; ++k)
        fluctuation += (frame.velocity[keyed[k].second] - mean).squaredNorm();
      counted += count;
    }
    first = last;
  }
  b.granular_temperature = counted ? fluctuation / (3.0 * counted) : 0.0;
  return b;
}

std::optional<Circulation> PeriodAverager::add(const sim::Frame& frame) {
  std::optional<Circulation> result;
  const double period = frame.time - previous_time_;
  if (!previous_.empty() && period > 0 && previous_.size() == frame.position.size()) {
    std::vector<Vec3> mid(previous_.size()), mean_velocity(previous_.size());
    for (std::size_t i = 0; i < previous_.size(); ++i) {
      mid[i] = 0.5 * (previous_[i] + frame.position[i]);
      mean_velocity[i] = (frame.position[i] - previous_[i]) / period;
    }
    result = circulation(mid, mean_velocity, geometry_);
  }
  previous_ = frame.position;
  previous_time_ = frame.time;
  return result;
}

}  // namespace panflow::analysis
