#include "sweep.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "counted.hpp"
#include "figure_files.hpp"
#include "interrupt.hpp"
#include "job_pool.hpp"
#include "panflow/core/error.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/io/sweep_io.hpp"
#include "sweep_outputs.hpp"

namespace panflow::app {

namespace fs = std::filesystem;
using analysis::StatePointResult;

namespace {

std::vector<std::string> pointSets(const std::vector<std::string>& sets, double f, double alpha) {
  std::vector<std::string> s = sets;
  s.push_back(io::setting("drive.frequency", f));
  s.push_back(io::setting("drive.phase_shift_deg", alpha));
  return s;
}

}  // namespace

int sweep(const SweepOptions& o) {
  // Everything that can be wrong with the input is found before any point
  // runs (and before MPI starts: an error on one rank would leave the others
  // waiting).
  const std::vector<figures::FigureFormat> formats = figureFormats(o.formats);
  const io::Scene base = io::loadSceneOrDefault(o.scene, o.sets);
  const std::vector<double> fs_values = io::parseSweepAxis(o.f_axis, "--f", false);
  const std::vector<double> alphas = io::parseSweepAxis(o.alpha_axis, "--alpha", true);
  for (double f : fs_values)
    if (f <= 0)
      throw InputError("--f " + o.f_axis + ": frequencies must be > 0 Hz (got " +
                       io::formatCsvNumber(f) + ")");
  const fs::path out =
      o.out_dir.empty() ? fs::path("output") / base.name / "sweep" : fs::path(o.out_dir);
  std::vector<PointJob> jobs;
  for (double f : fs_values)
    for (double a : alphas)
      jobs.push_back(makePointJob(o.scene, pointSets(o.sets, f, a),
                                  out / "points" / io::statePointStem(f, a), o.replicas));

  MpiSession mpi;
  if (o.progress && mpi.rank() == 0)
    std::fprintf(stderr, "sweep: %s (%zu f x %zu alpha) in %s\n",
                 counted(jobs.size(), "point").c_str(), fs_values.size(), alphas.size(),
                 out.string().c_str());
  const PoolOutcome outcome = runPointJobs({.self = o.self,
                                            .jobs = o.jobs,
                                            .thumbnails = o.thumbnails,
                                            .movies = o.movies,
                                            .retry_failed = o.retry_failed,
                                            .progress = o.progress},
                                           jobs, mpi);

  int code = outcome.completed ? 0 : 130;  // rank 0's own below
  if (mpi.rank() == 0) {
    std::vector<StatePointResult> results;
    for (const auto& r : jobResults(jobs))
      if (r) results.push_back(*r);
    const auto failed = static_cast<std::size_t>(std::count_if(
        results.begin(), results.end(),
        [](const StatePointResult& r) { return r.status != analysis::RunStatus::Completed; }));
    // Completed but too short to classify: neither failed nor a regime.
    const auto not_classified = static_cast<std::size_t>(
        std::count_if(results.begin(), results.end(), [](const StatePointResult& r) {
          return r.status == analysis::RunStatus::Completed && !r.regime;
        }));
    if (!outcome.completed || results.size() != jobs.size()) {
      // Combined outputs only for a whole grid: a partial CSV would look complete.
      removeSweepOutputs(out);
      // Said once: by a forced exit instead, if one got here first.
      if (!outcome.completed) finishStopCleanup();
      std::fprintf(stderr,
                   "sweep: %s with %zu of %s done; run the same command again to "
                   "continue (done points are kept)\n",
                   outcome.completed ? "stopped" : "interrupted", results.size(),
                   counted(jobs.size(), "point").c_str());
      code = outcome.completed ? 2 : 130;
    } else if (!writeSweepOutputs(out, base, results, formats, o.report)) {
      mpi.stop();  // the other ranks stopped too: no broadcast
      finishStopCleanup();
      std::fprintf(stderr,
                   "sweep: interrupted while writing the combined outputs (none kept); run the "
                   "same command again to write them (%s kept)\n",
                   counted(results.size(), "point").c_str());
      code = 130;
    } else {
      const std::string short_runs =
          not_classified ? ", " + std::to_string(not_classified) +
                               " not classified: too short after the transient (run longer)"
                         : "";
      std::fprintf(stderr, "sweep: %s (%zu failed%s); outputs in %s\n",
                   counted(results.size(), "point").c_str(), failed, short_runs.c_str(),
                   out.string().c_str());
      code = failed ? 2 : 0;
    }
  }
  return mpi.broadcast(code);
}

}  // namespace panflow::app
