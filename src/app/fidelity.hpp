// "Model no more than a scene needs": a scene may state its purpose
// (run.fidelity = "preview" | "figure" | "measurement", or run.error_target
// for omega_t and omega_r) instead of a method; panflow then picks the
// cheapest setting of the chart (chart_settings.hpp) that met it at the
// chart's state point nearest to the scene's (f, alpha), and says what it
// picked and why. The chart is the built-in one measured on the default
// scene (scenes/default.chart.csv, docs/accuracy.md) or run.chart.
#pragma once

#include <string>

#include "panflow/io/scene.hpp"

namespace panflow::app {

struct FidelityChoice {
  bool applied = false;  // false: the scene states no purpose; it runs as given
  std::string setting;   // the chart setting picked
  std::string reason;    // one paragraph for the run summary
};

// The scene with the picked setting's overrides applied (unchanged if no
// purpose is stated). InputError if the chart cannot be read or has no
// usable point.
io::Scene applyFidelity(const io::Scene& scene, FidelityChoice& choice);

}  // namespace panflow::app
