#include "panflow/sim/initial.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::sim {

double Rng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
}

ParticleState makeRandomBed(const SimConfig& config, double fill_fraction, std::uint64_t seed) {
  const double sigma = config.material.sigma;
  const double phi = std::clamp(fill_fraction, 0.05, 0.5);
  const double spacing = sigma * std::cbrt(kPi / (6 * phi));  // one sphere per cube
  const double jitter = 0.5 * (spacing - sigma) * 0.999;      // keeps neighbours >= sigma apart
  const double reach = config.pan.radius - 0.5 * sigma - std::sqrt(2.0) * jitter;
  const double top = config.pan.has_lid ? config.pan.lid_height - 0.5 * sigma - jitter
                                        : std::numeric_limits<double>::infinity();
  Rng rng(seed);
  PanKinematics kin(config.pan);
  const PanPose pose = kin.pose(config.pan.drive_start);
  // Inside the side wall: distance from the tilted axis (M1), or the horizontal
  // distance from C for the vertical wall (ModelApproximations::vertical_wall).
  const Eigen::Matrix3d pan_to_lab = kin.orientation(pose);
  auto inside = [&](const Vec3& site) {
    if (!config.approximations.vertical_wall) return std::hypot(site.x(), site.y()) <= reach;
    const Vec3 lab = pose.centre + pan_to_lab * site;  // kin.toLab(pose, site)
    return std::hypot(lab.x() - pose.centre.x(), lab.y() - pose.centre.y()) <= reach;
  };

  // Sites layer by layer (pan coordinates: origin at C, z along n).
  const int half = static_cast<int>(std::floor(reach / spacing));
  std::vector<Vec3> sites;
  const long n = config.particles;
  for (int layer = 0; static_cast<long>(sites.size()) < n; ++layer) {
    const double z = 0.5 * sigma + jitter + layer * spacing;
    if (z > top) {
      char used[96];
      if (phi != fill_fraction)  // the loosest lattice placed is 0.05
        std::snprintf(used, sizeof used,
                      "%g (run.fill_fraction = %g raised to the loosest bed placed)", phi,
                      fill_fraction);
      else
        std::snprintf(used, sizeof used, "%g", phi);
      throw InputError("the random bed does not fit: " + std::to_string(n) +
                       " particles at fill fraction " + used +
                       " reach above the lid (run.fill_fraction higher, physics.lid_height "
                       "higher, or fewer particles)");
    }
    std::vector<Vec3> layer_sites;
    for (int ix = -half; ix <= half; ++ix)
      for (int iy = -half; iy <= half; ++iy) {
        const double x = ix * spacing, y = iy * spacing;
        if (inside(Vec3(x, y, z))) layer_sites.emplace_back(x, y, z);
      }
    // Random order within the layer, so a partial top layer is random.
    for (std::size_t k = layer_sites.size(); k > 1; --k)
      std::swap(layer_sites[k - 1], layer_sites[rng.next() % k]);
    for (const Vec3& s : layer_sites) {
      if (static_cast<long>(sites.size()) == n) break;
      sites.push_back(s);
    }
    if (layer_sites.empty())
      throw InputError("the random bed does not fit: the pan is narrower than one particle");
  }

  const double v_scale = 0.1 * std::sqrt(config.material.gravity * sigma);
  ParticleState st;
  st.position.reserve(n);
  for (const Vec3& s : sites) {
    const Vec3 jittered = s + Vec3(rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter),
                                   rng.uniform(-jitter, jitter));
    st.position.push_back(kin.toLab(pose, jittered));
    st.velocity.emplace_back(v_scale * rng.normal(), v_scale * rng.normal(),
                             v_scale * rng.normal());
    st.spin.emplace_back(Vec3::Zero());
  }
  return st;
}

}  // namespace panflow::sim
