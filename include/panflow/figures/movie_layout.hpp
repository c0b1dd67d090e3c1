// Where the parts of a movie frame go, so that none of them covers the pan:
// the text panel in a band along the top, the colour bar (or the tracer
// key) in a column at the right under the band, the section inset in a
// column at the left under the band, and the 3D picture in what is left
// (the renderer fits the pan into it: render::RenderConfig::margins).
#pragma once

#include "panflow/figures/canvas.hpp"

namespace panflow::figures {

struct MovieLayoutRequest {
  int width = 1280, height = 720;  // the frame [px]
  // The text panel's size (frameTextSize of the widest lines it will show);
  // empty: no panel and no band.
  Rect panel;
  Rect key;      // the colour bar's or key's footprint (size only); empty: none
  Rect inset;    // the section inset's size; empty: none
  int gap = 12;  // between the parts and from the frame's edges
};

struct MovieLayout {
  Rect panel, key, inset;  // placed (empty if not requested)
  Rect picture;            // the rest of the frame
  // The frame's edges to the picture's (picture = frame less these).
  int left = 0, top = 0, right = 0, bottom = 0;
};

// The panel at the top-left corner (gap from both edges); the band it takes
// spans the frame's width down to gap under the panel. The key right-aligned
// (gap from the right edge), centred in the height under the band; the inset
// at the bottom left (gap from both edges); the picture between the left and
// right columns (each as wide as its part plus two gaps) under the band.
// Parts too large for the frame are shrunk to fit it (keeping the panel's
// and key's width first); the picture keeps at least a quarter of each side.
MovieLayout movieFrameLayout(const MovieLayoutRequest& request);

}  // namespace panflow::figures
