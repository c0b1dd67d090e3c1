// `panflow report DIR`: the report page of a run or a sweep folder (report.hpp).
#include <cstdio>
#include <string>

#include "cli_options.hpp"
#include "command.hpp"
#include "report.hpp"

namespace panflow::app {
namespace {

std::string dir;
bool announce = true;

void addOptions(CLI::App& command) {
  command.add_option("DIR", dir, "the folder of a run or a sweep")->required();
  addQuietFlag(command, announce, "no line naming the page");
}

int run() {
  const std::filesystem::path page = writeReport(dir);
  if (announce) std::fprintf(stderr, "report: %s\n", page.string().c_str());
  return 0;
}

const CommandRegistration registration{Command{
    "report",
    "Write index.html into the folder of a run or a sweep: a static page (no server, no "
    "network, links only to files in the folder) that opens from file:// in any browser. A "
    "sweep's page shows the phase diagram (click a cell or use the arrow keys: the point's "
    "regime, reason, omega_t and omega_r, thumbnail and clip; the address names the point) and "
    "the circulation curves; a run's shows the movie, poster, field figures, the measures over "
    "time, the summary, the scene and the provenance. See docs/outputs.md.",
    85, true, addOptions, run}};

}  // namespace
}  // namespace panflow::app
