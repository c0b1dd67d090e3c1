// The cell grid both methods search for neighbours: the 27-cell block around
// a cell, checked against every cell of the grid.
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "panflow/sim/cell_grid.hpp"

namespace {

using panflow::sim::CellGrid;
using panflow::sim::MaterialParams;
using panflow::sim::PanParams;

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

TEST(CellGrid, AOneCellGridIsItsOwnOnlyNeighbour) {
  CellGrid g{};
  g.dims[0] = g.dims[1] = g.dims[2] = 1;
  std::vector<int> visited;
  g.forEachNeighbourCell(0, [&](int c) { visited.push_back(c); });
  EXPECT_EQ(visited, std::vector<int>{0});
}

}  // namespace
