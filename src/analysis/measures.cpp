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
  // Per particle, with d its distance from the axis, t = z x r/d its
  // tangent and a = r - (ring point below it) its offset from the ring:
  //   omega_t term  v.t / d           = (x v_y - y v_x) / d^2,
  //   omega_r term  v.(t x a) / |a|^2 = (dz (x v_x + y v_y) / d - (d - r_o) v_z)
  //                                     / ((d - r_o)^2 + dz^2),   dz = z - h_o:
  // one square root and two divisions instead of hypot, a norm and five
  // divisions (docs/benchmarks.md, "The circulation measure").
  double sum_t = 0, sum_r = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& r = position[i];
    const Vec3& v = velocity[i];
    const double d2 = r.x() * r.x() + r.y() * r.y();
    if (d2 < 1e-24) continue;  // on the axis: no direction; contributes nothing
    const double d = std::sqrt(d2), inv_d = 1 / d;
    sum_t += (r.x() * v.y() - r.y() * v.x()) * (inv_d * inv_d);
    const double out = d - geo.ring_radius, dz = r.z() - geo.ring_height;
    const double a2 = out * out + dz * dz;
    if (a2 < 1e-24) continue;
    sum_r += (dz * (r.x() * v.x() + r.y() * v.y()) * inv_d - out * v.z()) / a2;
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
    auto cell = [&](double x) {
      return static_cast<std::uint64_t>(std::floor(x / edge) + (1 << 20)) & 0x1fffff;
    };
    keyed[i] = {(cell(r.x()) << 42) | (cell(r.y()) << 21) | cell(r.z()),
                static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  double fluctuation = 0;
  std::size_t counted = 0;
  for (std::size_t first = 0; first < n;) {
    std::size_t last = first;
    Vec3 sum = Vec3::Zero();
    while (last < n && keyed[last].first == keyed[first].first)
      sum += frame.velocity[keyed[last++].second];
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

RadialZones radialZones(const std::vector<Vec3>& position, const std::vector<Vec3>& velocity,
                        const MeasureGeometry& geo) {
  RadialZones z;
  const std::size_t n = position.size();
  if (n == 0) return z;
  // Heights above the bottom where it crosses the z axis (the tilt moves the
  // rim by +-0.3 sigma, small against a third of the bed).
  const double bottom = geo.ring_height - 0.75 * geo.bed_depth;
  std::vector<double> height(n);
  for (std::size_t i = 0; i < n; ++i) height[i] = position[i].z() - bottom;
  std::vector<double> sorted = height;
  const auto third = static_cast<std::ptrdiff_t>(n / 3),
             two_thirds = static_cast<std::ptrdiff_t>(2 * n / 3);
  std::nth_element(sorted.begin(), sorted.begin() + third, sorted.end());
  const double cut_low = sorted[third];
  std::nth_element(sorted.begin(), sorted.begin() + two_thirds, sorted.end());
  const double cut_high = sorted[two_thirds];
  const double ring_cut = geo.pan_radius / std::sqrt(2.0);
  double sum[RadialZones::kLayers][RadialZones::kRings] = {};
  long count[RadialZones::kLayers][RadialZones::kRings] = {};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& r = position[i];
    const double d = std::hypot(r.x(), r.y());
    if (d < 1e-12) continue;  // on the axis: no radial direction
    const int layer = height[i] < cut_low ? 0 : (height[i] < cut_high ? 1 : 2);
    const int ring = d < ring_cut ? 0 : 1;
    sum[layer][ring] += (velocity[i].x() * r.x() + velocity[i].y() * r.y()) / d;
    ++count[layer][ring];
  }
  for (int l = 0; l < RadialZones::kLayers; ++l)
    for (int k = 0; k < RadialZones::kRings; ++k)
      z.v[l][k] = count[l][k] ? sum[l][k] / static_cast<double>(count[l][k]) : 0.0;
  return z;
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
    zones_ = radialZones(mid, mean_velocity, geometry_);
  }
  previous_ = frame.position;
  previous_time_ = frame.time;
  return result;
}

}  // namespace panflow::analysis
