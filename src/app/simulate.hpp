// The `simulate` job: scene -> engine -> frames -> measures and files.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "interrupt.hpp"  // requestStop(), stopRequested(): the job stops at the next frame
#include "panflow/analysis/state_point.hpp"
#include "panflow/io/scene.hpp"
#include "sinks.hpp"

namespace panflow::app {

// What a finished (or failed) run reports back to an in-process caller.
struct SimulateResult {
  std::string status;  // "completed" | "failed" | "interrupted"
  // The state point's measures, regime (classification needs at least 4
  // periods after the transient; regime "" otherwise, reason says why),
  // failure diagnosis and cost.
  analysis::StatePointResult point;
  // Stroboscopic frames (pan phase 0) at the start and end of the averaging.
  sim::Frame first_mark, last_mark;
};

// M4 protocol: the drive time before averaging starts, 2 s (half the run if
// that is shorter).
double transientTime(const io::Scene& scene);

struct SimulateOptions {
  std::string out_dir;  // empty: output/<scene name>
  bool progress = true;
  bool summary_line = true;  // the one-line result on stderr at the end
  // An additional frame consumer (the movie of `panflow run`), built once the
  // run's config, output folder and time span [t0, t_end] are known.
  std::function<std::unique_ptr<FrameSink>(const sim::SimConfig&, const std::string& out_dir,
                                           double t0, double t_end)>
      extra_sink;
  SimulateResult* result = nullptr;  // filled when given
  // Wall-time limit [s]; 0: derived from the scene's estimate (run_budget.hpp).
  double wall_limit = 0;
};

// The wall-time check of a run's loop: a "[budget] ..." diagnosis once the
// run took longer than `limit` seconds, or is on course to need twice that;
// "" while it is within bounds.
std::string wallTimeExceeded(double wall, double limit, double fraction_done, double t,
                             double t_end);

// Runs the scene and writes its outputs; returns the process exit code
// (0 ok, 2 physics failure, 130 interrupted). Throws InputError on bad input.
int simulate(const io::Scene& scene, const SimulateOptions& options);

}  // namespace panflow::app
