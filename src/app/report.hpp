// The report page of a run or a sweep (`panflow report DIR`, `run --report`,
// `sweep --report`): one self-contained static index.html in the folder,
// which opens from file:// in any browser with no server and no network. It
// links only to files in the folder (relative links) and carries its own
// small style sheet and script. docs/outputs.md describes the page.
#pragma once

#include <filesystem>
#include <string>

namespace panflow::app {

enum class ReportKind { Run, Sweep };

// A folder with sweep.csv is a sweep's, one with summary.toml a run's;
// InputError naming the folder and what it lacks otherwise.
ReportKind reportKind(const std::filesystem::path& dir);

// Writes <dir>/index.html (atomically) and returns its path. InputError if
// the folder is neither a run's nor a sweep's, or a file the page is made
// from cannot be read (naming it).
std::filesystem::path writeReport(const std::filesystem::path& dir);

}  // namespace panflow::app
