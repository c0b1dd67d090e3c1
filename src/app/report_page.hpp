// The fixed parts of the report page (report.hpp): the head with its style
// sheet, the footer, and the scripts of the sweep and run pages. The
// scripts put text into the page with textContent only, so no value read
// from a file can become markup.
#pragma once

#include <string>

namespace panflow::app {

// <!DOCTYPE html> up to </head>, with `title` (escaped) and the style sheet.
std::string pageHead(const std::string& title);
// The footer: the panflow that wrote the page and `provenance` (escaped;
// empty: none).
std::string pageFooter(const std::string& provenance);
// The sweep page's script: reads the points from the JSON element
// #points-data, makes the phase diagram's cells (rect.cell) select a point
// (click, arrow keys, the URL fragment #f=<f>&alpha=<alpha>) and fills the
// details panel. Any script error is written into the page (body
// data-errors, #script-errors), so a headless browser's DOM shows it.
const char* sweepScript();
// The run page's script: the same error marker, and the page marked ready.
const char* runScript();

}  // namespace panflow::app
