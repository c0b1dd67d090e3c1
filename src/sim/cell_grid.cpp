#include "panflow/sim/cell_grid.hpp"

#include <algorithm>
#include <cmath>

namespace panflow::sim {

CellGrid CellGrid::forPan(const PanParams& pan, const MaterialParams& m, double cell_factor) {
  CellGrid g;
  const double s = m.sigma;
  const double tilt = std::tan(pan.tilt);
  const double height = pan.has_lid ? pan.lid_height : 20 * s;
  // Horizontal reach: the orbit, the radius, and the tilted axis's lean at the top.
  const double half = pan.radius + pan.orbit_radius + (height + s) * std::sin(pan.tilt) + s;
  const double z_lo = -(pan.radius + 2 * pan.orbit_radius + s) * tilt - s;
  const double z_hi =
      height / std::cos(pan.tilt) + (pan.radius + 2 * pan.orbit_radius + s) * tilt + s;
  const double edge = s * std::max(cell_factor, 1.0);
  g.origin = Vec3(-half, -half, z_lo);
  const double extent[3] = {2 * half, 2 * half, z_hi - z_lo};
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = std::max(1, static_cast<int>(std::floor(extent[a] / edge)));
    g.size[a] = extent[a] / g.dims[a];
  }
  g.open_top = !pan.has_lid;
  return g;
}

bool CellGrid::locate(const Vec3& r, int out[3]) const {
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    // Stay in double until the range check: a huge coordinate must not
    // overflow the cast.
    double k = std::floor((r[a] - origin[a]) / size[a]);
    if (a == 2 && open_top && k >= dims[2]) k = dims[2] - 1;
    if (!(k >= 0 && k < dims[a])) inside = false;
    out[a] = static_cast<int>(std::clamp(std::isfinite(k) ? k : 0.0, 0.0, double(dims[a] - 1)));
  }
  return inside;
}

}  // namespace panflow::sim
