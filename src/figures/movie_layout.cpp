// Placement of the movie frame's parts (see movie_layout.hpp).
#include "panflow/figures/movie_layout.hpp"

#include <algorithm>

namespace panflow::figures {

MovieLayout movieFrameLayout(const MovieLayoutRequest& q) {
  MovieLayout l;
  const int g = std::max(0, q.gap);
  const int min_w = std::max(16, q.width / 4), min_h = std::max(16, q.height / 4);
  if (!q.panel.empty()) {
    const int h = std::min(q.panel.h, q.height - min_h - 2 * g);
    l.panel = {g, g, std::min(q.panel.w, q.width - 2 * g), std::max(0, h)};
    l.top = l.panel.empty() ? 0 : l.panel.bottom() + g;
  }
  const int below = q.height - l.top;  // the columns' height
  if (!q.key.empty()) {
    const int w = std::min(q.key.w, std::max(0, q.width - min_w - 2 * g));
    const int h = std::min(q.key.h, below - 2 * g);
    if (w > 0 && h > 0) {
      l.key = {q.width - g - w, l.top + (below - h) / 2, w, h};
      l.right = w + 2 * g;
    }
  }
  if (!q.inset.empty()) {
    // Scaled down as a whole (it is a figure) to the room left and under the band.
    const double room_w = q.width - l.right - min_w - 2 * g, room_h = below - 2 * g;
    const double s = std::min({1.0, room_w / q.inset.w, room_h / q.inset.h});
    const int w = static_cast<int>(q.inset.w * s), h = static_cast<int>(q.inset.h * s);
    if (w > 0 && h > 0) {
      l.inset = {g, q.height - g - h, w, h};
      l.left = w + 2 * g;
    }
  }
  l.picture = {l.left, l.top, q.width - l.left - l.right, q.height - l.top - l.bottom};
  return l;
}

}  // namespace panflow::figures
