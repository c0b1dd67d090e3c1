// `panflow figure`: the paper's field figures of one state point (model.md M5).
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace panflow::app {

// --kind: the figure drawn; its name is the stem of the files it writes.
enum class FigureKind { VelocityBottom, VelocitySection, Pressure, Slice };

// The drive time the velocity figures average by default: the paper's 400
// snapshots 1 ms apart (docs/model.md M5), the last 0.4 s of the run.
inline constexpr double kDefaultFigureWindow = 0.4;

struct FigureOptions {
  std::string scene;              // "" = built-in default (or the snapshot's embedded scene)
  std::vector<std::string> sets;  // --set overrides
  FigureKind kind = FigureKind::VelocityBottom;
  std::string from;     // snapshot file to average instead of simulating
  std::string out_dir;  // "" = output/<scene>
  // Velocity kinds average the frames with drive time in (end - window, end]:
  // `window` 0 = kDefaultFigureWindow, `window_end` NaN = the last frame.
  double window = 0;
  double window_end = std::numeric_limits<double>::quiet_NaN();
  double azimuth_deg = 0;      // section / slice azimuth (lab frame)
  bool follow_normal = false;  // section turns with the pan normal instead
  double duration = -1;        // overrides run.duration
  double revolutions = 0;      // pressure: revolutions to average after the transient (paper 300)
  std::vector<std::string> formats;  // --format: png, svg, pdf (empty: png)
  bool progress = true;
};

int makeFigure(const FigureOptions& options);

// The kinds' names in the order of FigureKind: "velocity-bottom",
// "velocity-section", "pressure", "slice".
const std::vector<std::string>& figureKinds();
const std::string& figureKindName(FigureKind kind);
// InputError naming the valid kinds for any other name.
FigureKind parseFigureKind(const std::string& name);

}  // namespace panflow::app
