// Colour maps (pure CPU): the figures and the particle colouring of the
// renderer sample the same tables.
//
// Maps, all sampled on t in [0, 1] (clamped; NaN gives the low end):
//   "viridis"   matplotlib's viridis (van der Walt & Smith, CC0), the published
//               256-entry table of matplotlib/_cm_listed.py, looked up exactly as
//               matplotlib's ListedColormap does: entry min(floor(256 t), 255).
//               viridis(0) = #440154, viridis(1) = #fde725, viridis(0.5) = entry 128.
//   "magma"     matplotlib's magma (same source, licence and lookup).
//   "diverging" Moreland's cool-warm ("Diverging Color Maps for Scientific
//               Visualization", 2009; matplotlib "coolwarm"), his published
//               33-point CoolWarmFloat33 table, linearly interpolated so that
//               t = 0.5 is exactly the neutral middle. Ends and middle:
//               t=0 (0.2298057, 0.298717966, 0.753683153) = (59, 76, 192) blue,
//               t=0.5 (0.865395197, 0.86541021, 0.865395561) = (221, 221, 221),
//               t=1 (0.705673158, 0.01555616, 0.150232812) = (180, 4, 38) red.
//               "coolwarm" is accepted as another name for it.
#pragma once

#include <string>
#include <vector>

#include "panflow/core/image.hpp"

namespace panflow::analysis {

// The colour of map `name` at t (clamped to [0, 1]), alpha 255.
// Unknown name: InputError listing the valid names.
Rgba colourMap(const std::string& name, double t);
// Valid names for colourMap, in the order they are listed in messages.
const std::vector<std::string>& colourMapNames();
bool isColourMap(const std::string& name);

// Qualitative palette for tracer bands (Okabe & Ito's colour-blind-safe
// palette without black): orange, sky blue, bluish green, yellow, blue,
// vermillion, reddish purple. bandColour(i) cycles through it.
Rgba bandColour(int band);
inline constexpr int kBandPaletteSize = 7;

}  // namespace panflow::analysis
