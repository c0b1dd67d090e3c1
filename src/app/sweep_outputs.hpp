// The combined outputs of a finished sweep (docs/sweep.md): sweep.csv,
// timings.csv and the figures.
#pragma once

#include <filesystem>
#include <vector>

#include "panflow/analysis/state_point.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/io/scene.hpp"

namespace panflow::app {

void writeSweepOutputs(const std::filesystem::path& sweep_dir, const io::Scene& base,
                       const std::vector<analysis::StatePointResult>& points,
                       const std::vector<figures::FigureFormat>& formats);
// Removes them (an unfinished sweep must not leave outputs that look complete).
void removeSweepOutputs(const std::filesystem::path& sweep_dir);

}  // namespace panflow::app
