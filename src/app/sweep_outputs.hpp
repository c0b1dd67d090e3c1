// The combined outputs of a finished sweep (docs/sweep.md): sweep.csv,
// timings.csv, the figures and the report page (index.html).
#pragma once

#include <filesystem>
#include <vector>

#include "panflow/analysis/state_point.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/io/scene.hpp"

namespace panflow::app {

// Writes them (index.html with `with_report`), sweep.csv, the mark of a
// finished sweep, after the others and before index.html, which is made from
// it. Looks at the stop flag (interrupt.hpp) before each output and after the
// last: a stop seen removes them all and returns false.
bool writeSweepOutputs(const std::filesystem::path& sweep_dir, const io::Scene& base,
                       const std::vector<analysis::StatePointResult>& points,
                       const std::vector<figures::FigureFormat>& formats, bool with_report);
// Removes them (an unfinished sweep must not leave outputs that look complete).
void removeSweepOutputs(const std::filesystem::path& sweep_dir);

}  // namespace panflow::app
