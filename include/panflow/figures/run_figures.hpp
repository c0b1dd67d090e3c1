// The measures of one run over time (the report page of a run): omega_t,
// omega_r and the bed's mean height against drive time, stacked panels
// sharing the time axis. Instantaneous values (per snapshot, measures.csv)
// as a thin light line, period averages (M5, period_measures.csv) as a bold
// line with a dot per period; a dashed line where the averaging starts
// (the end of the transient).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "panflow/figures/canvas.hpp"
#include "panflow/figures/figure.hpp"
#include "panflow/figures/plot.hpp"

namespace panflow::figures {

struct RunMeasures {
  // Per snapshot: drive time [s], omega_t, omega_r [rad/s], mean centre
  // height above the bottom [m]. Equal lengths (com_height may be empty).
  std::vector<double> drive_time, omega_t, omega_r, com_height;
  // Per pan period: drive time at its end [s], omega_t, omega_r [rad/s].
  std::vector<double> period_drive_time, omega_t_period, omega_r_period;
  double transient = NAN;  // drive time where the averaging starts [s]; NaN: no line
  double sigma = 0;        // particle diameter [m]: heights in units of it (0: in mm)
};

struct RunFigureInfo {
  std::string title, subtitle;
  int width = 1200;
  int plot_height = 170;  // per panel [px]
  FigureStyle style;
};

// The layout the figure uses: one PlotAxes per panel, top to bottom.
std::vector<PlotAxes> runMeasuresLayout(const RunMeasures& measures, const RunFigureInfo& info,
                                        int* height = nullptr);

// panflow::Error if there is no finite value to draw, or the series
// lengths do not match. The instantaneous lines are thinned to at most two
// samples (the smallest and largest) per pixel column, so a long run gives
// a small SVG; their y range covers the period averages and the central 90 %
// of the instantaneous values (the orbit makes them swing far wider; the
// rest is clipped).
Canvas runMeasuresFigure(const RunMeasures& measures, const RunFigureInfo& info);

}  // namespace panflow::figures
