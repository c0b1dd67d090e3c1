// Figures to files: one drawing written in each format asked for
// (`--format png|svg|pdf`, repeatable or comma-separated).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "panflow/figures/canvas.hpp"

namespace panflow::app {

// The formats named (png, svg, pdf; duplicates once, in the order given);
// empty: PNG alone. InputError naming --format and the valid names.
std::vector<figures::FigureFormat> figureFormats(const std::vector<std::string>& names);

// Writes <stem>.png / .svg / .pdf for each format, each all or nothing.
void writeFigure(const figures::Canvas& canvas, const std::filesystem::path& stem,
                 const std::vector<figures::FigureFormat>& formats);

// "png, svg": the extensions, for messages.
std::string formatList(const std::vector<figures::FigureFormat>& formats);

// Removes <stem>.<ext> of every format.
void removeFigure(const std::filesystem::path& stem);

}  // namespace panflow::app
