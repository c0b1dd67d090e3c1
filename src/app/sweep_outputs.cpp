#include "sweep_outputs.hpp"

#include "panflow/io/sweep_io.hpp"

namespace panflow::app {

namespace fs = std::filesystem;

namespace {
const char* const kOutputs[] = {"sweep.csv", "timings.csv", "circulation.png", "phase_diagram.png",
                                "atlas.png"};
}

void writeSweepOutputs(const fs::path& dir, const io::Scene& /*base*/,
                       const std::vector<analysis::StatePointResult>& points) {
  io::writeSweepCsv((dir / "sweep.csv").string(), points);
  io::writeSweepTimingsCsv((dir / "timings.csv").string(), points);
}

void removeSweepOutputs(const fs::path& dir) {
  for (const char* name : kOutputs) fs::remove(dir / name);
}

}  // namespace panflow::app
