// The cell grid both methods search for neighbours: the 27-cell block around
// a cell, checked against every cell of the grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "panflow/core/types.hpp"
#include "panflow/sim/cell_grid.hpp"
#include "panflow/sim/initial.hpp"

namespace {

using panflow::Vec3;
using panflow::sim::CellGrid;
using panflow::sim::MaterialParams;
using panflow::sim::PanParams;
using panflow::sim::Rng;

// Every cell whose coordinates differ from `cell`'s by at most one on each
// axis, in ascending index order (z slowest, x fastest).
std::vector<int> neighbourCellsByScan(const CellGrid& g, int cell) {
  const int cx = cell % g.dims[0], cy = (cell / g.dims[0]) % g.dims[1];
  const int cz = cell / (g.dims[0] * g.dims[1]);
  std::vector<int> cells;
  for (int z = 0; z < g.dims[2]; ++z)
    for (int y = 0; y < g.dims[1]; ++y)
      for (int x = 0; x < g.dims[0]; ++x)
        if (std::abs(x - cx) <= 1 && std::abs(y - cy) <= 1 && std::abs(z - cz) <= 1)
          cells.push_back(g.index(x, y, z));
  return cells;
}

TEST(CellGrid, NeighbourCellsAreTheBlockAroundTheCellInIndexOrder) {
  PanParams small;
  small.radius = 2 * 0.0115;  // a few cells per axis: many cells on a face or an edge
  small.lid_height = 2 * 0.0115;
  for (const PanParams& pan : {PanParams{}, small}) {
    const CellGrid g = CellGrid::forPan(pan, MaterialParams{}, 1.0);
    for (int cell = 0; cell < g.cellCount(); ++cell) {
      std::vector<int> visited;
      g.forEachNeighbourCell(cell, [&](int c) { visited.push_back(c); });
      ASSERT_EQ(visited, neighbourCellsByScan(g, cell)) << "cell " << cell;
    }
  }
}

// The pruned block: the cells of the 27 in the same order, none missing that
// holds a point within reach (random point pairs filed by the grid itself),
// and the far corners left out.
TEST(CellGrid, CellsWithinReachAreThoseOfTheBlockThatHoldNearPoints) {
  const double sigma = 0.0115, reach = 1.5 * sigma;
  const CellGrid g = CellGrid::forPan(PanParams{}, MaterialParams{}, 1.5);
  Rng rng(5);
  auto cellOf = [&](const Vec3& r) {
    int c[3];
    return g.locate(r, c) ? g.index(c[0], c[1], c[2]) : -1;
  };
  auto randomPoint = [&]() {
    Vec3 r;
    for (int a = 0; a < 3; ++a) r[a] = g.origin[a] + rng.uniform(1.1, g.dims[a] - 1.1) * g.size[a];
    return r;
  };
  std::size_t pruned_total = 0, block_total = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 p = randomPoint();
    const int cell = cellOf(p);
    ASSERT_GE(cell, 0);
    std::vector<int> block, pruned;
    g.forEachNeighbourCell(cell, [&](int c) { block.push_back(c); });
    g.forEachNeighbourCellWithin(cell, p, reach, 1e-9 * sigma, [&](int c) { pruned.push_back(c); });
    // A subsequence of the block, in its order.
    auto at = block.begin();
    for (int c : pruned) {
      at = std::find(at, block.end(), c);
      ASSERT_NE(at, block.end()) << "cell " << c << " not in the block, or out of order";
    }
    // Points just inside the reach (some on the box faces' round-off) are in visited cells.
    for (int m = 0; m < 20; ++m) {
      Vec3 d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      if (d.squaredNorm() > 1 || d.squaredNorm() < 1e-6) continue;
      const Vec3 q = p + (reach * (1 - 1e-12) * rng.uniform(0.9, 1.0) / d.norm()) * d;
      const int cq = cellOf(q);
      ASSERT_NE(std::find(pruned.begin(), pruned.end(), cq), pruned.end())
          << "a point at " << (q - p).norm() / sigma << " sigma is in a skipped cell";
    }
    pruned_total += pruned.size();
    block_total += block.size();
  }
  // About 20.6 of 27 cells for a cell edge at the reach: the corners often go.
  EXPECT_LT(double(pruned_total), 0.85 * double(block_total));
}

TEST(CellGrid, AOneCellGridIsItsOwnOnlyNeighbour) {
  CellGrid g{};
  g.dims[0] = g.dims[1] = g.dims[2] = 1;
  std::vector<int> visited;
  g.forEachNeighbourCell(0, [&](int c) { visited.push_back(c); });
  EXPECT_EQ(visited, std::vector<int>{0});
}

}  // namespace
