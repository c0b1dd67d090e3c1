// The `simulate` job: scene -> engine -> frames -> measures and files.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "panflow/io/scene.hpp"
#include "sinks.hpp"

namespace panflow::app {

struct SimulateOptions {
  std::string out_dir;  // empty: output/<scene name>
  bool progress = true;
  // An additional frame consumer (the movie of `panflow run`), built once the
  // run's config, output folder and time span [t0, t_end] are known.
  std::function<std::unique_ptr<FrameSink>(const sim::SimConfig&, const std::string& out_dir,
                                           double t0, double t_end)>
      extra_sink;
};

// Runs the scene and writes its outputs; returns the process exit code
// (0 ok, 2 physics failure, 130 interrupted). Throws InputError on bad input.
int simulate(const io::Scene& scene, const SimulateOptions& options);

// Set by the SIGINT handler; the job stops at the next frame.
void requestStop();

}  // namespace panflow::app
