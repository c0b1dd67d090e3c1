// The `simulate` job: scene -> engine -> frames -> measures and files.
#pragma once

#include <string>

#include "panflow/io/scene.hpp"

namespace panflow::app {

struct SimulateOptions {
  std::string out_dir;  // empty: output/<scene name>
  bool progress = true;
};

// Runs the scene and writes its outputs; returns the process exit code
// (0 ok, 2 physics failure, 130 interrupted). Throws InputError on bad input.
int simulate(const io::Scene& scene, const SimulateOptions& options);

// Set by the SIGINT handler; the job stops at the next frame.
void requestStop();

}  // namespace panflow::app
