// Figures as SVG to inline in an HTML page (the report page of a run or a
// sweep, docs/outputs.md): the SVG document Canvas::encode writes, made fit
// to sit beside other figures in one page.
//
// Cairo names the glyphs, clip paths and images of a document with ids
// ("glyph0-1", "clip1", "image5") that every document repeats; two figures
// in one HTML page would then draw each other's glyphs. inlineSvg prefixes
// every id and every reference to one (href="#...", url(#...)), drops the
// XML declaration (not allowed inside HTML) and lets the figure scale with
// the page (the viewBox keeps its coordinates: one unit per figure pixel).
#pragma once

#include <string>
#include <vector>

#include "panflow/analysis/state_point.hpp"
#include "panflow/figures/canvas.hpp"
#include "panflow/figures/sweep_figures.hpp"

namespace panflow::figures {

// `svg`: a document as Canvas::encode(Svg) writes it. `id_prefix`: letters,
// digits, '-' and '_' only (panflow::Error otherwise). `extra_elements` is
// inserted as is before the closing </svg> (drawn on top, in the figure's
// pixel coordinates). `root_attributes` are added to the <svg> element (e.g.
// ` class="figure" role="img"`). panflow::Error if `svg` has no <svg> element.
std::string inlineSvg(const std::string& svg, const std::string& id_prefix,
                      const std::string& extra_elements = "",
                      const std::string& root_attributes = "");

// A figure canvas as inline SVG (encode + inlineSvg).
std::string inlineSvg(const Canvas& figure, const std::string& id_prefix,
                      const std::string& extra_elements = "",
                      const std::string& root_attributes = "");

// The phase diagram (sweep_figures.hpp) as inline SVG with one transparent
// <rect class="cell"> over each point's cell (phaseDiagramCells), on top so
// that a page can make the cells clickable:
//   id="<id_prefix>cell-<frequency index>-<alpha index>"
//   data-point="<index into points>" data-f="<f>" data-alpha="<alpha>"
//   data-fi="<frequency index>" data-ai="<alpha index>"
// (numbers in shortest round-trip form, as in sweep.csv), and a <title>
// naming the point and its regime (a tooltip).
std::string phaseDiagramInlineSvg(const std::vector<analysis::StatePointResult>& points,
                                  const SweepFigureInfo& info, const std::string& id_prefix);

}  // namespace panflow::figures
