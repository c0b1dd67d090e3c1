// The lab-frame cell grid both simulation methods search for neighbours: a
// fixed grid covering the pan's whole reach, with cells no smaller than the
// neighbour distance, so that only the 27 cells around a particle's cell can
// hold its neighbours.
#pragma once

#include <algorithm>

#include "panflow/core/types.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim {

struct CellGrid {
  Vec3 origin;
  Vec3 size;  // cell edge per axis
  int dims[3];
  bool open_top;  // no lid: the top layer extends upwards without end

  // Cells of edge sigma * max(cell_factor, 1) covering everything a particle
  // in this pan can reach.
  static CellGrid forPan(const PanParams& pan, const MaterialParams& m, double cell_factor);
  int cellCount() const { return dims[0] * dims[1] * dims[2]; }
  int index(int ix, int iy, int iz) const { return ix + dims[0] * (iy + dims[1] * iz); }
  // Cell coordinates of a point (clamped into the grid when `clamp`); false if outside.
  bool locate(const Vec3& r, int out[3]) const;

  // Calls visit(c) for the index of every cell of the 3 x 3 x 3 block around
  // `cell` that lies in the grid, z slowest and x fastest (the order fixes the
  // order of the neighbours found, and so the trajectories).
  template <class Visit>
  void forEachNeighbourCell(int cell, Visit&& visit) const {
    const int cx = cell % dims[0];
    const int cy = (cell / dims[0]) % dims[1];
    const int cz = cell / (dims[0] * dims[1]);
    const int z0 = std::max(cz - 1, 0), z1 = std::min(cz + 1, dims[2] - 1);
    const int y0 = std::max(cy - 1, 0), y1 = std::min(cy + 1, dims[1] - 1);
    const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, dims[0] - 1);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) visit(index(x, y, z));
  }

  // The cells of forEachNeighbourCell(cell) that may hold a point closer than
  // `reach` to `point` (a point filed in `cell`), in the same order: a corner
  // or edge cell of the block whose box is farther than `reach` is skipped.
  // `slack` absorbs the round-off of the filing.
  template <class Visit>
  void forEachNeighbourCellWithin(int cell, const Vec3& point, double reach, double slack,
                                  Visit&& visit) const {
    const int c[3] = {cell % dims[0], (cell / dims[0]) % dims[1], cell / (dims[0] * dims[1])};
    // Squared distance from the point to the layer below (0), own (1) and
    // above (2) along each axis.
    double d2[3][3];
    for (int a = 0; a < 3; ++a) {
      const double lo = origin[a] + c[a] * size[a];
      const double below = std::max(point[a] - lo - slack, 0.0);
      const double above = std::max(lo + size[a] - point[a] - slack, 0.0);
      d2[a][0] = below * below;
      d2[a][1] = 0;
      d2[a][2] = above * above;
    }
    const double reach2 = reach * reach;
    const int z0 = std::max(c[2] - 1, 0), z1 = std::min(c[2] + 1, dims[2] - 1);
    const int y0 = std::max(c[1] - 1, 0), y1 = std::min(c[1] + 1, dims[1] - 1);
    const int x0 = std::max(c[0] - 1, 0), x1 = std::min(c[0] + 1, dims[0] - 1);
    // The cells within reach are listed first, without a branch per cell
    // (which corner and edge cells are in reach depends on where the point
    // lies in its cell, and a branch on it was mispredicted often).
    int within[27];
    int count = 0;
    for (int z = z0; z <= z1; ++z) {
      const double dz = d2[2][z - c[2] + 1];
      for (int y = y0; y <= y1; ++y) {
        const double dyz = dz + d2[1][y - c[1] + 1];
        for (int x = x0; x <= x1; ++x) {
          within[count] = index(x, y, z);
          count += dyz + d2[0][x - c[0] + 1] < reach2;
        }
      }
    }
    for (int k = 0; k < count; ++k) visit(within[k]);
  }
};

}  // namespace panflow::sim
