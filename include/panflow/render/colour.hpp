// Per-particle colouring for the 3D view (pure CPU, no GL), through the
// colour maps of panflow/analysis/colour_maps.hpp.
#pragma once

#include <string>
#include <vector>

#include "panflow/analysis/colour_maps.hpp"
#include "panflow/core/image.hpp"
#include "panflow/render/config.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/kinematics.hpp"

namespace panflow::render {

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
// bottom plane), so the bands deform with the flow. The `tracer_bands` bands
// hold equal numbers of particles (quantiles of the first frame's values:
// band sizes differ by at most one), so that no band is a handful of
// saltating particles; with a configured range (colour_min < colour_max) they
// are equal slices of that range instead. Band b is coloured bandColour(b),
// band 0 holding the smallest values. A frame with a different particle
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
  // Tracer modes, once the bands are fixed: the value range of each band,
  // band b from edges[b] to edges[b + 1] (tracerBands() + 1 ascending values;
  // inner edges halfway between neighbouring bands' values), and how many
  // particles each band holds. Empty before the first frame.
  const std::vector<double>& bandEdges() const { return edges_; }
  std::vector<int> bandCounts() const;
  // Whether the bands hold equal counts (no configured range).
  bool equalCountBands() const { return !config_range_; }
  // The key of the bands: a heading ("tracer bands, equal counts: initial
  // height above the bottom") and one label per band, band 0 first, giving
  // its range in units of `unit` metres named unit_name ("0.50–1.21 σ",
  // band 0 and the last marked "(bottom)"/"(top)" or "(centre)"/"(rim)").
  // Empty labels before the bands are fixed.
  std::string bandHeading() const;
  std::vector<std::string> bandLabels(double unit, const std::string& unit_name = "\u03c3") const;
  // Forget the range (unless from the config) and the tracer bands.
  void reset();

 private:
  double value(const sim::Frame& frame, std::size_t i, const sim::PanPose& pose) const;
  void autoRange(const std::vector<double>& v);
  void assignBands(const std::vector<double>& v);

  ColourMode mode_;
  std::string map_;
  sim::PanKinematics kinematics_;
  Options options_;
  bool config_range_ = false;
  bool fixed_ = false;
  double min_ = 0, max_ = 1;
  std::vector<int> bands_;  // tracer modes: band per particle, from the first frame
  std::vector<double> edges_;
};

}  // namespace panflow::render
