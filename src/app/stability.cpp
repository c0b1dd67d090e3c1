#include "stability.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "counted.hpp"
#include "figure_files.hpp"
#include "interrupt.hpp"
#include "job_pool.hpp"
#include "panflow/analysis/method_comparison.hpp"
#include "panflow/figures/chart_figures.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/provenance.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/io/sweep_io.hpp"

namespace panflow::app {

namespace fs = std::filesystem;
using analysis::StabilityCell;

namespace {

struct StabilityRowSetting {
  io::Method method;
  std::string name, slug;
  std::vector<std::string> sets;
};

// The settings where each method is known to break (docs/stability.md), next
// to the one that works.
std::vector<StabilityRowSetting> rowSettings() {
  const std::string dem = "engine.method=\"dem\"";
  const io::Method ed_method = io::Method::EventDriven, dem_method = io::Method::Dem;
  return {
      {ed_method, "model: e(v) and TC 2 µs", "ed_model", {}},
      {ed_method, "no TC model", "ed_no_tc", {"physics.tc_time=0"}},
      {ed_method,
       "constant e and no TC",
       "ed_constant_e",
       {"physics.velocity_dependent_restitution=false", "physics.tc_time=0"}},
      {ed_method,
       "ε_b = 0.4 and no TC",
       "ed_eb04",
       {"physics.bottom_restitution=0.4", "physics.tc_time=0"}},
      {ed_method, "root tolerance 0.05 σ", "ed_root_loose", {"engine.root_tolerance=0.05"}},
      {dem_method, "defaults (dt = t_c/25)", "dem_default", {dem}},
      {dem_method, "dt = t_c/5", "dem_dt5", {dem, "dem.steps_per_contact=5"}},
      {dem_method, "dt = t_c/1.5", "dem_dt1", {dem, "dem.steps_per_contact=1.5"}},
      {dem_method, "soft k = 300 N/m", "dem_soft", {dem, "dem.stiffness=300"}},
  };
}

}  // namespace

int stability(const StabilityOptions& o) {
  const std::vector<figures::FigureFormat> formats = figureFormats(o.formats);
  std::vector<std::string> base_sets = o.sets;
  if (o.validate) base_sets.push_back(io::setting("engine.validate", true));
  if (o.quick)
    base_sets.insert(base_sets.begin(),
                     {"physics.particles=300", "physics.pan_radius=\"6 sigma\""});
  const io::Scene base = io::loadSceneOrDefault(o.scene, base_sets);
  const std::vector<double> frequencies = io::parseSweepAxis(o.f_axis, "--f", false);
  const fs::path out =
      o.out_dir.empty() ? fs::path("output") / base.name / "stability" : fs::path(o.out_dir);
  const auto rows = rowSettings();
  std::vector<PointJob> jobs;
  for (const StabilityRowSetting& row : rows)
    for (double f : frequencies) {
      std::vector<std::string> sets = base_sets;
      sets.insert(sets.end(),
                  {io::setting("run.duration", o.duration), io::setting("drive.frequency", f)});
      sets.insert(sets.end(), row.sets.begin(), row.sets.end());
      jobs.push_back(
          makePointJob(o.scene, sets, out / "runs" / (row.slug + "_f" + io::formatCsvNumber(f))));
      jobs.back().label = row.name;
    }
  MpiSession mpi;
  if (o.progress && mpi.rank() == 0)
    std::fprintf(stderr, "stability: %s x %s in %s\n", counted(rows.size(), "setting").c_str(),
                 counted(frequencies.size(), "frequency", "frequencies").c_str(),
                 out.string().c_str());
  const PoolOutcome outcome = runPointJobs({.self = o.self,
                                            .jobs = o.jobs,
                                            .thumbnails = false,
                                            .progress = o.progress,
                                            .what = "stability"},
                                           jobs, mpi);
  if (mpi.rank() != 0) return mpi.broadcast(outcome.completed ? 0 : 130);
  if (!outcome.completed) {
    finishStopCleanup();  // said once: by a forced exit instead, if one got here first
    std::fprintf(stderr, "stability: interrupted; run the same command again to continue\n");
    return mpi.broadcast(130);
  }

  const auto results = jobResults(jobs);
  std::vector<StabilityCell> cells;
  std::ostringstream csv;
  const std::vector<std::string> columns{"method",
                                         "setting",
                                         "frequency",
                                         "status",
                                         "failure_kind",
                                         "events_per_particle_per_second",
                                         "wall_seconds_per_simulated_second",
                                         "note"};
  csv << io::csvPreamble(columns, io::provenanceLine());
  for (std::size_t i = 0; i < columns.size(); ++i) csv << (i > 0 ? "," : "") << columns[i];
  csv << "\n";
  for (std::size_t ri = 0; ri < rows.size(); ++ri)
    for (std::size_t fi = 0; fi < frequencies.size(); ++fi) {
      const auto& r = results[ri * frequencies.size() + fi];
      if (!r) continue;
      StabilityCell c;
      c.frequency = frequencies[fi];
      c.method = rows[ri].method;
      c.setting = rows[ri].name;
      c.cost = r->simulated_time > 0 ? r->wall_seconds / r->simulated_time : 0;
      const double rate =
          r->simulated_time > 0 ? r->events / (base.sim.particles * r->simulated_time) : 0;
      if (r->status != analysis::RunStatus::Completed) {
        c.status = analysis::StabilityStatus::Failed;
        c.failure_kind = r->failure_kind.value_or(FailureKind::Failed);
        c.note = r->failure;
      } else if (c.method == io::Method::EventDriven && rate > o.slow_events) {
        c.status = analysis::StabilityStatus::Slow;
        char buf[160];
        std::snprintf(
            buf, sizeof buf,
            "%.0f events per particle per simulated second (limit %.0f): enduring contacts", rate,
            o.slow_events);
        c.note = buf;
      } else {
        c.status = analysis::StabilityStatus::Valid;
        c.note = r->regime ? std::string(analysis::nameOf(*r->regime)) : "completed";
      }
      csv << analysis::nameOf(c.method) << "," << io::csvLabel(c.setting) << ","
          << io::formatCsvNumber(c.frequency) << "," << analysis::nameOf(c.status) << ","
          << io::csvLabel(nameOf(c.failure_kind)) << "," << io::formatCsvNumber(rate) << ","
          << io::formatCsvNumber(c.cost) << "," << io::csvLabel(c.note) << "\n";
      cells.push_back(c);
    }
  io::writeFileAtomic((out / "stability.csv").string(), csv.str());
  figures::StabilityMapInfo info;
  info.title = "Where methods fail";
  info.subtitle = base.name + ": N = " + std::to_string(base.sim.particles) + ", " +
                  io::formatCsvNumber(o.duration) + " s of drive per run; slow: more than " +
                  io::formatCsvNumber(o.slow_events) + " events per particle per simulated second";
  writeFigure(figures::stabilityMap(cells, info), out / "stability", formats);
  std::fprintf(stderr, "stability: %s; the stability map and stability.csv in %s\n",
               counted(cells.size(), "cell").c_str(), out.string().c_str());
  return mpi.broadcast(0);
}

}  // namespace panflow::app
