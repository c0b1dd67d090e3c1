// What `panflow chart` compares: the representative state points and the
// settings (methods and levels of modelling), each a list of scene
// overrides, so every run is an ordinary scene and shows in its resolved
// scene what it approximated.
#pragma once

#include <string>
#include <vector>

#include "panflow/io/scene.hpp"

namespace panflow::app {

struct ChartPoint {
  std::string label;  // "toroidal inward"
  std::string slug;   // file-name part
  std::string scene;  // scene file ("" = built-in default)
  std::vector<std::string> sets;
  io::Scene load() const;
};

struct ChartSetting {
  std::string name;  // "dem, dt = t_c/10"
  std::string slug;
  io::Method method = io::Method::EventDriven;
  std::vector<std::string> sets;
  double duration_factor = 1;  // run length relative to the chart's duration
  bool reference = false;
};

// One point per scene (labelled by the scene name), or the built-in
// representative points of the default scene: heap (10 Hz, 144°), toroidal
// inward (25.5 Hz, 144°), toroidal outward (25 Hz, 0°), gas (140 Hz, 144°)
// — classified so by panflow's own sweep (docs/accuracy.md). quick: a tiny
// bed (300 particles, R = 6 sigma) at two points, for tests.
std::vector<ChartPoint> chartPoints(const std::vector<std::string>& scenes,
                                    const std::vector<std::string>& sets, bool quick);

// The reference first (exact event-driven, reference_factor times longer,
// another seed so its noise is independent), then the exact method at the
// chart's length, the named approximations and the DEM settings.
std::vector<ChartSetting> chartSettings(const io::Scene& base, double reference_factor, bool quick);

}  // namespace panflow::app
