// The stroboscopic thumbnail of a state point (issue: regimes): the bed at
// pan phase 0 at the end of the averaging, seen from above, beside a
// vertical cross-section; particles coloured by their radial band at the
// start of the averaging, so circulation shows as mixed bands.
#pragma once

#include "panflow/core/image.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/sim/frame.hpp"

namespace panflow::app {

inline constexpr int kThumbnailSize = 192;  // px, the top view's side
// Tracer bands of initial radius (equal counts) the thumbnails are coloured by.
inline constexpr int kThumbnailTracerBands = 5;

// `first`: the frame that fixes the tracer bands; `last`: the one drawn.
Image stateThumbnail(const io::Scene& scene, const sim::Frame& first, const sim::Frame& last);

}  // namespace panflow::app
