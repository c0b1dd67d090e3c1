// Colour maps and per-particle colouring (pure CPU, no GL).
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
#include "panflow/render/config.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::render {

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

// Signed quantities (Tangential, Radial) use a diverging map and a range
// symmetric about zero.
bool isSignedMode(ColourMode mode);
// Tracer modes colour by bands of an initial value, not through a map.
bool isTracerMode(ColourMode mode);
// The quantity and its unit, for the colour bar: "speed |v| [m/s]", ...
std::string colourModeLabel(ColourMode mode);
// "viridis" for magnitudes, "diverging" for signed modes.
std::string defaultColourMap(ColourMode mode);

// Turns frames into one colour per particle for config.colour.
//
// Range: config.colour_min/colour_max if min < max; otherwise automatic from
// the first frame coloured: the 2nd to 98th percentile of the values
// (symmetric about zero for signed modes: +-max(|p2|, |p98|)), then fixed for
// all later frames. A first frame whose values have no spread (e.g. a bed at
// rest for Speed) does not fix the range: a provisional one is used and the
// next frame tries again.
//
// Tracer modes remember each particle's band from the first frame coloured
// (by initial horizontal radius sqrt(x^2 + y^2), or initial height above the
// bottom plane), so the bands deform with the flow. The bands split the range
// (config or the first frame's min..max) into `tracer_bands` equal slices,
// coloured bandColour(0), bandColour(1), ... A frame with a different particle
// count than the remembered bands re-initialises them (and their range).
//
// Quantities (lab frame, r = particle centre, v its velocity, omega its spin):
//   Speed |v|; Height n(t).r - bottomOffset() (above the bottom plane, M1);
//   Tangential v.(z x r^), Radial v.r^ with r^ the horizontal radial unit
//   vector from the lab z-axis (model.md M5; 0 on the axis); Spin |omega|.
class ParticleColours {
 public:
  struct Options {
    int tracer_bands = 5;
    Rgba uniform = {222, 143, 62, 255};  // warm ochre, reads well on grey and white
  };

  // InputError if config.colour_map is not a valid map name.
  ParticleColours(const RenderConfig& config, const sim::PanKinematics& kinematics);
  ParticleColours(const RenderConfig& config, const sim::PanKinematics& kinematics,
                  const Options& options);

  // One colour per particle of `frame` (fixes the range / bands on first use).
  std::vector<Rgba> colours(const sim::Frame& frame);
  void colours(const sim::Frame& frame, std::vector<Rgba>& out);

  // The scalar that is mapped, per particle (no state change).
  std::vector<double> values(const sim::Frame& frame) const;

  ColourMode mode() const { return mode_; }
  // The range mapped onto the map's ends (tracer modes: the band range).
  // Before the first frame, and while provisional, hasFixedRange() is false.
  double rangeMin() const { return min_; }
  double rangeMax() const { return max_; }
  bool hasFixedRange() const { return fixed_; }
  // Fix the range by hand (overrides the automatic one); min < max.
  void setRange(double min, double max);
  const std::string& mapName() const { return map_; }
  std::string label() const { return colourModeLabel(mode_); }
  // Whether a continuous colour bar makes sense (not for Uniform / tracers).
  bool hasColourBar() const;
  int tracerBands() const { return options_.tracer_bands; }
  // Forget the range (unless from the config) and the tracer bands.
  void reset();

 private:
  double value(const sim::Frame& frame, std::size_t i, const sim::PanPose& pose) const;
  void autoRange(const std::vector<double>& v);

  ColourMode mode_;
  std::string map_;
  sim::PanKinematics kinematics_;
  Options options_;
  bool config_range_ = false;
  bool fixed_ = false;
  double min_ = 0, max_ = 1;
  std::vector<int> bands_;  // tracer modes: band per particle, from the first frame
};

}  // namespace panflow::render
