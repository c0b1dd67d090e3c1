// Contour lines of a scalar on a regular grid (marching squares), for drawing
// the contact-zone pressure (model.md M5) and other fields.
#pragma once

#include <vector>

#include "panflow/analysis/fields.hpp"

namespace panflow::analysis {

struct Point2 {
  double x = 0, y = 0;
};

struct Segment {
  Point2 a, b;
};

// Marching squares on nodal values: grid[i + nx j] is the value at
// (x0 + i dx, y0 + j dy), i in [0, nx), j in [0, ny). A node is "above" when
// its value >= level. Every square whose corners are not all on one side gives
// one segment, or two for a saddle (diagonal corners above, the other two
// below); the saddle is resolved by the mean of the four corners: if it is
// >= level the two above corners are joined through the square and the
// segments cut off the below corners, otherwise they cut off the above corners.
// Crossings are linearly interpolated along the square's edges, always from the
// edge's lower-index node, so neighbouring squares produce bit-identical shared
// endpoints (segments chain exactly). Squares with a non-finite corner are
// skipped; zero-length segments (a contour through a node) are dropped.
// Throws panflow::Error if grid.size() != nx * ny or nx, ny < 0.
std::vector<Segment> contourSegments(const std::vector<double>& grid, int nx, int ny, double x0,
                                     double y0, double dx, double dy, double level);

// The field's values at its cell centres as the nodes.
std::vector<Segment> contourSegments(const ScalarField& field, double level);

// Up to `count` contour levels strictly between min and max, all multiples of
// one "nice" step (1, 2, 2.5 or 5 times a power of ten), the smallest such
// step that gives no more than `count` levels. Empty if count < 1, either
// bound is not finite or max <= min.
std::vector<double> contourLevels(double min, double max, int count);

}  // namespace panflow::analysis
