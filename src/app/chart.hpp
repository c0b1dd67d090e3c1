// The `chart` job: speed against accuracy. Each method and level of
// modelling (settings) runs at a few representative state points and is
// compared with a long exact event-driven reference (docs/accuracy.md).
#pragma once

#include <string>
#include <vector>

namespace panflow::app {

struct ChartOptions {
  // Scenes, one state point each; empty: the representative points of the
  // built-in default scene (heap, toroidal inward, toroidal outward, gas).
  std::vector<std::string> scenes;
  std::vector<std::string> sets;  // overrides for every run
  double duration = 0;            // driven time per run [s]; 0: the scene's run.duration
  double reference_factor = 3;    // the reference runs this many times longer
  bool quick = false;  // tiny configuration (tests): 300 particles, R = 6 sigma, 2 points
  int jobs = 0;
  std::string out_dir;               // default output/chart (or output/<scene>/chart for one scene)
  std::vector<std::string> formats;  // --format: png, svg, pdf (empty: png)
  bool progress = true;
  std::string self;
};

// 0 when every run completed or failed with a diagnosis that the chart
// reports; 130 interrupted; 2 if the reference of some point failed.
int chart(const ChartOptions& options);

}  // namespace panflow::app
