#include "panflow/analysis/contours.hpp"

#include <array>
#include <cmath>
#include <string>

#include "panflow/core/error.hpp"

namespace panflow::analysis {

namespace {

struct Nodes {
  const std::vector<double>& v;
  int nx;
  double x0, y0, dx, dy, level;

  double at(int i, int j) const {
    return v[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j];
  }
  // Crossing on the edge from node (i, j) to (i + 1, j) (horizontal) or to
  // (i, j + 1) (vertical); always computed from the lower-index node so the
  // squares on both sides of the edge get the same bits.
  Point2 crossing(int i, int j, bool horizontal) const {
    const double va = at(i, j);
    const double vb = horizontal ? at(i + 1, j) : at(i, j + 1);
    const double t = (level - va) / (vb - va);  // vb != va: one is >= level, the other below
    if (horizontal) return {x0 + (i + t) * dx, y0 + j * dy};
    return {x0 + i * dx, y0 + (j + t) * dy};
  }
};

}  // namespace

std::vector<Segment> contourSegments(const std::vector<double>& grid, int nx, int ny, double x0,
                                     double y0, double dx, double dy, double level) {
  if (nx < 0 || ny < 0 ||
      grid.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny))
    throw Error("contourSegments: grid of " + std::to_string(grid.size()) + " values for " +
                std::to_string(nx) + " x " + std::to_string(ny) + " nodes");
  std::vector<Segment> out;
  if (!std::isfinite(level)) return out;
  const Nodes nodes{grid, nx, x0, y0, dx, dy, level};
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      // Corners counter-clockwise: 0 = (i, j), 1 = (i+1, j), 2 = (i+1, j+1), 3 = (i, j+1).
      const std::array<double, 4> c = {nodes.at(i, j), nodes.at(i + 1, j), nodes.at(i + 1, j + 1),
                                       nodes.at(i, j + 1)};
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]) ||
          !std::isfinite(c[3]))
        continue;
      int mask = 0;
      for (int k = 0; k < 4; ++k) mask |= (c[k] >= level ? 1 : 0) << k;
      if (mask == 0 || mask == 15) continue;
      // Edge e between corners e and e+1: 0 bottom, 1 right, 2 top, 3 left.
      auto edge = [&](int e) {
        switch (e) {
          case 0:
            return nodes.crossing(i, j, true);
          case 1:
            return nodes.crossing(i + 1, j, false);
          case 2:
            return nodes.crossing(i, j + 1, true);
          default:
            return nodes.crossing(i, j, false);
        }
      };
      auto emit = [&](int ea, int eb) {
        const Segment s{edge(ea), edge(eb)};
        if (s.a.x != s.b.x || s.a.y != s.b.y) out.push_back(s);
      };
      // Cut off corner k: the segment joins its two edges, (k - 1) mod 4 and k.
      auto cut = [&](int k) { emit((k + 3) % 4, k); };
      if (mask == 5 || mask == 10) {
        // Saddle: the centre value decides which diagonal pair is joined.
        const bool centre_above = 0.25 * (c[0] + c[1] + c[2] + c[3]) >= level;
        const bool even_above = mask == 5;  // corners 0 and 2 above
        if (centre_above == even_above) {
          cut(1);  // the above pair (0, 2) is joined: cut off corners 1 and 3
          cut(3);
        } else {
          cut(0);
          cut(2);
        }
        continue;
      }
      int ends[2], n = 0;
      for (int e = 0; e < 4; ++e)
        if (((mask >> e) & 1) != ((mask >> ((e + 1) % 4)) & 1)) ends[n++] = e;
      emit(ends[0], ends[1]);  // exactly two crossed edges outside saddles
    }
  return out;
}

std::vector<Segment> contourSegments(const ScalarField& field, double level) {
  const FieldGrid& g = field.grid;
  return contourSegments(field.value, g.nx, g.ny, g.centreX(0), g.centreY(0), g.dx, g.dy, level);
}

std::vector<double> contourLevels(double min, double max, int count) {
  std::vector<double> levels;
  if (count < 1 || !std::isfinite(min) || !std::isfinite(max) || !(max > min)) return levels;
  const double range = max - min;
  // Start one decade below the step that would give `count + 1` gaps and walk
  // up through 1, 2, 2.5, 5 x 10^e until no more than `count` levels fit.
  int e = static_cast<int>(std::floor(std::log10(range / (count + 1)))) - 1;
  static const double mantissa[] = {1, 2, 2.5, 5};
  for (;; ++e) {
    const double decade = std::pow(10.0, std::abs(e));
    for (double m : mantissa) {
      // k * m * 10^e, divided rather than multiplied for e < 0 so that
      // 3 x 0.2 prints as 0.6.
      auto value = [&](double k) { return e >= 0 ? k * m * decade : k * m / decade; };
      const double step = value(1);
      double k_lo = std::floor(min / step) + 1;
      double k_hi = std::ceil(max / step) - 1;
      while (value(k_lo) <= min) ++k_lo;
      while (value(k_lo - 1) > min) --k_lo;
      while (value(k_hi) >= max) --k_hi;
      while (value(k_hi + 1) < max) ++k_hi;
      if (k_hi - k_lo + 1 <= count) {
        for (double k = k_lo; k <= k_hi; ++k) levels.push_back(k == 0 ? 0.0 : value(k));
        return levels;
      }
    }
  }
}

}  // namespace panflow::analysis
