// `panflow figure`: the paper's field figures of one state point (model.md M5).
#pragma once

#include <string>
#include <vector>

namespace panflow::app {

struct FigureOptions {
  std::string scene;              // "" = built-in default (or the snapshot's embedded scene)
  std::vector<std::string> sets;  // --set overrides
  std::string kind;               // velocity-bottom | velocity-section | pressure | slice
  std::string from;               // snapshot file to average instead of simulating
  std::string out_dir;            // "" = output/<scene>
  long snapshots = 400;           // frames averaged for velocity fields (M5: 400, 1 ms apart)
  double azimuth_deg = 0;         // section / slice azimuth (lab frame)
  bool follow_normal = false;     // section turns with the pan normal instead
  double duration = -1;           // overrides run.duration
  double revolutions = 0;  // pressure: revolutions to average after the transient (paper 300)
  std::vector<std::string> formats;  // --format: png, svg, pdf (empty: png)
  bool progress = true;
};

int makeFigure(const FigureOptions& options);

inline const std::vector<std::string>& figureKinds() {
  static const std::vector<std::string> kinds{"velocity-bottom", "velocity-section", "pressure",
                                              "slice"};
  return kinds;
}

}  // namespace panflow::app
