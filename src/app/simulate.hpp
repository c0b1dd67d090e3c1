// The `simulate` job: scene -> engine -> frames -> measures and files.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fidelity.hpp"
#include "interrupt.hpp"  // requestStop(), stopRequested(): the job stops at the next frame
#include "panflow/analysis/regime.hpp"
#include "panflow/analysis/state_point.hpp"
#include "panflow/io/atomic_file.hpp"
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

// M4 protocol: the drive time before averaging starts, 2 s (half the run if
// that is shorter).
double transientTime(const io::Scene& scene);

// One run is three stages:
//   RunPlan plan = planRun(scene, out_dir);   // the folder, the resolved scene, the initial bed
//   ... the caller builds its own sinks from the plan (the movie of `run`, a figure's fields) ...
//   RunOutcome outcome = runPlanned(plan, std::move(sinks), options);
// runPlanned adds the measure sinks (snapshots, measures.csv, period_measures.csv,
// trajectory, contact zone), runs the frames through all of them, summarises the
// run as a state point and writes summary.toml. simulate() is the stages in a row.

// What planRun settled before the first frame.
struct RunPlan {
  io::Scene scene;  // as run: after the fidelity choice (fidelity.hpp)
  FidelityChoice fidelity;
  sim::SimConfig config;  // the scene's, with drive_start from the initial state
  std::filesystem::path out_dir;
  double t0 = 0, t_end = 0;  // the frames' time span [s]
  double transient = 0;      // drive time before averaging (transientTime)
  sim::ParticleState initial;
  std::string resolved_scene;  // scene.resolved.toml, already written
  std::string scene_hash;      // of resolved_scene
  // Outputs older than this are left from an earlier run (file times come from
  // the kernel's coarse clock, so compare file times with file times).
  std::filesystem::file_time_type started;
  // summary.toml's room, reserved before the run so that a disk that fills up
  // during it still gets a summary saying why.
  std::unique_ptr<io::AtomicFile> summary_file;
  // Clears the summary registered for a stop forced from outside (interrupt.hpp).
  struct ForcedStopSummary {
    ForcedStopSummary() = default;
    ForcedStopSummary(ForcedStopSummary&& other) noexcept : active(other.active) {
      other.active = false;
    }
    ForcedStopSummary& operator=(ForcedStopSummary&&) = delete;
    ~ForcedStopSummary();
    bool active = true;
  } forced_stop_summary;
};

// Applies the fidelity choice, checks the run budget, claims the output folder
// (empty out_dir: output/<scene name>), writes scene.resolved.toml, reserves
// summary.toml and makes the initial state (a random bed settled from t = 0, or
// a saved frame continued on its own clock). Throws InputError on bad input.
RunPlan planRun(const io::Scene& scene, const std::string& out_dir);

struct RunOptions {
  bool progress = true;
  bool summary_line = true;  // the one-line result on stderr at the end
  // Wall-time limit [s]; 0: derived from the scene's estimate (run_budget.hpp).
  double wall_limit = 0;
};

// How a run ended, for an in-process caller.
struct RunOutcome {
  // The process exit code: 0 ok, 1 an output could not be written, 2 failed
  // (physics or budget), 130 interrupted.
  int exit_code = 0;
  analysis::RunStatus status = analysis::RunStatus::Completed;
  // The state point's measures, regime (classification needs at least 4
  // periods after the transient; no regime otherwise, reason says why),
  // failure diagnosis and cost.
  analysis::StatePointResult point;
  // Stroboscopic frames (pan phase 0) at the start and end of the averaging.
  sim::Frame first_mark, last_mark;
  RunRecord record;  // the series the point was made from
};

using FrameSinks = std::vector<std::unique_ptr<FrameSink>>;

// Runs the plan's frames through the measure sinks and `own_sinks` (a null
// entry is skipped), commits every output if the run completed, writes
// summary.toml and, if asked, the one-line result on stderr.
RunOutcome runPlanned(RunPlan& plan, FrameSinks own_sinks, const RunOptions& options);

// The wall-time check of a run's loop: a "[budget] ..." diagnosis once the
// run took longer than `limit` seconds, or is on course to need twice that;
// "" while it is within bounds.
std::string wallTimeExceeded(double wall, double limit, double fraction_done, double t,
                             double t_end);

// planRun and runPlanned without sinks of the caller's own.
RunOutcome simulate(const io::Scene& scene, const std::string& out_dir, const RunOptions& options);

// Runs the scene with `replicas` seeds (run.seed, run.seed + 1, ...), each
// into <out>/replica-<k>/ as simulate() writes it, and writes <out>/summary.toml
// with the combined measures (regime.hpp combineReplicas) and regime. The
// outcome holds the combined point and the first seed's marks. Stops at the
// first replica that fails or is interrupted; its code is the exit code.
// `first_replica_sinks` (if given) makes the first seed's own sinks from its plan.
RunOutcome simulateReplicas(
    const io::Scene& scene, const std::string& out_dir, const RunOptions& options, int replicas,
    const std::function<FrameSinks(const RunPlan&)>& first_replica_sinks = nullptr);

}  // namespace panflow::app
