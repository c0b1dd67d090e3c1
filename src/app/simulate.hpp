// The `simulate` job: scene -> engine -> frames -> measures and files.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "interrupt.hpp"  // requestStop(), stopRequested(): the job stops at the next frame
#include "panflow/analysis/regime.hpp"
#include "panflow/analysis/state_point.hpp"
#include "panflow/io/scene.hpp"
#include "sinks.hpp"

namespace panflow::app {

// The series of one run after the transient that the state point's measures
// and its classification are made from (several runs: replicas).
struct RunRecord {
  analysis::RunSeries series;                     // what the classifier reads
  std::vector<double> com_height, height_spread;  // [m], per bed sample
  double omega_t_instant = 0, omega_r_instant = 0;
};
RunRecord runRecord(const PeriodSink& periods, const SnapshotSink& snapshots);

// The state point's means with standard errors combined over the runs
// (regime.hpp combineReplicas) and its regime; frequency and alpha from the
// config. The cost, status and failure fields are left for the caller.
analysis::StatePointResult statePoint(const sim::SimConfig& config,
                                      const std::vector<RunRecord>& runs);

// What a finished (or failed) run reports back to an in-process caller.
struct SimulateResult {
  analysis::RunStatus status = analysis::RunStatus::Completed;
  // The state point's measures, regime (classification needs at least 4
  // periods after the transient; regime "" otherwise, reason says why),
  // failure diagnosis and cost.
  analysis::StatePointResult point;
  // Stroboscopic frames (pan phase 0) at the start and end of the averaging.
  sim::Frame first_mark, last_mark;
  RunRecord record;  // the series the point was made from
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

// Runs the scene with `replicas` seeds (run.seed, run.seed + 1, ...), each
// into <out>/replica-<k>/ as simulate() writes it, and writes <out>/summary.toml
// with the combined measures (regime.hpp combineReplicas) and regime. The
// result (if asked) holds the combined point and the first seed's marks.
// Stops at the first replica that fails or is interrupted; returns its code.
int simulateReplicas(const io::Scene& scene, const SimulateOptions& options, int replicas);

}  // namespace panflow::app
