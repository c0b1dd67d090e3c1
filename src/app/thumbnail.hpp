// The stroboscopic thumbnail of a state point (docs/sweep.md, regimes): the bed at
// pan phase 0 at the end of the averaging, seen from above, beside a
// vertical cross-section; particles coloured by their radial band at the
// start of the averaging, so circulation shows as mixed bands.
#pragma once

#include <memory>

#include "panflow/core/image.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/sim/frame.hpp"

namespace panflow::app {

inline constexpr int kThumbnailSize = 192;  // px, the top view's side
// Tracer bands of initial radius (equal counts) the thumbnails are coloured by.
inline constexpr int kThumbnailTracerBands = 5;

// Draws thumbnails of one run in turn (the stroboscopic clip: one per pan
// period) with one renderer. The first frame given, to fixBands() or draw(),
// fixes the tracer bands.
class ThumbnailPainter {
 public:
  // `config`: the run's (its drive start decides the pan's pose).
  ThumbnailPainter(const io::Scene& scene, const sim::SimConfig& config);
  ~ThumbnailPainter();
  ThumbnailPainter(const ThumbnailPainter&) = delete;
  ThumbnailPainter& operator=(const ThumbnailPainter&) = delete;

  void fixBands(const sim::Frame& frame);
  // Top view beside the section; the same size for every frame.
  Image draw(const sim::Frame& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// `first`: the frame that fixes the tracer bands; `last`: the one drawn.
Image stateThumbnail(const io::Scene& scene, const sim::Frame& first, const sim::Frame& last);

}  // namespace panflow::app
