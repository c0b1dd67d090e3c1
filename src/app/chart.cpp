#include "chart.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "chart_settings.hpp"
#include "counted.hpp"
#include "figure_files.hpp"
#include "interrupt.hpp"
#include "job_pool.hpp"
#include "panflow/analysis/method_comparison.hpp"
#include "panflow/core/error.hpp"
#include "panflow/figures/chart_figures.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/provenance.hpp"
#include "panflow/io/scene.hpp"

namespace panflow::app {

namespace fs = std::filesystem;
using analysis::ChartEntry;
using analysis::StatePointResult;

namespace {

// Difference of two angles in degrees, in [0, 180].
double angleError(double a, double b) {
  const double d = std::remainder(a - b, 360.0);
  return std::abs(d);
}

ChartEntry compare(const ChartPoint& point, const ChartSetting& setting,
                   const StatePointResult& run, const StatePointResult& reference) {
  ChartEntry e;
  e.point = point.label;
  e.frequency = run.frequency;
  e.alpha_deg = run.alpha_deg;
  e.setting = setting.name;
  e.method = setting.method;
  e.is_reference = setting.reference;
  e.status = run.status;
  if (run.status != analysis::RunStatus::Completed)
    e.failure_kind = run.failure_kind.value_or(FailureKind::Failed);
  e.cost = run.simulated_time > 0 ? run.wall_seconds / run.simulated_time : NAN;
  e.work_rate = run.wall_seconds > 0 ? run.events / run.wall_seconds : NAN;
  e.error_omega_t = std::abs(run.omega_t - reference.omega_t);
  e.error_omega_r = std::abs(run.omega_r - reference.omega_r);
  e.error_com_height = std::abs(run.com_height - reference.com_height);
  e.error_azimuth_deg = angleError(run.contact_azimuth_deg, reference.contact_azimuth_deg);
  e.reference_se_omega_t = reference.omega_t_se;
  e.reference_se_omega_r = reference.omega_r_se;
  e.reference_se_com_height = reference.com_height_se;
  e.reference_se_azimuth_deg = reference.contact_azimuth_se_deg;
  e.same_regime = run.regime == reference.regime && run.radial == reference.radial;
  return e;
}

void writeChartCsv(const fs::path& path, const std::vector<ChartEntry>& entries) {
  const std::vector<std::string> columns{"point",
                                         "frequency",
                                         "alpha_deg",
                                         "setting",
                                         "method",
                                         "is_reference",
                                         "status",
                                         "failure_kind",
                                         "same_regime",
                                         "wall_seconds_per_simulated_second",
                                         "work_per_wall_second",
                                         "error_omega_t",
                                         "error_omega_r",
                                         "error_com_height",
                                         "error_azimuth_deg",
                                         "reference_se_omega_t",
                                         "reference_se_omega_r",
                                         "reference_se_com_height",
                                         "reference_se_azimuth_deg"};
  std::ostringstream s;
  s << io::csvPreamble(columns, io::provenanceLine());
  for (std::size_t i = 0; i < columns.size(); ++i) s << (i > 0 ? "," : "") << columns[i];
  s << "\n";
  for (const ChartEntry& e : entries) {
    s << io::csvLabel(e.point) << "," << io::formatCsvNumber(e.frequency) << ","
      << io::formatCsvNumber(e.alpha_deg) << "," << io::csvLabel(e.setting) << ","
      << analysis::nameOf(e.method) << "," << (e.is_reference ? 1 : 0) << ","
      << analysis::nameOf(e.status) << "," << io::csvLabel(nameOf(e.failure_kind)) << ","
      << (e.same_regime ? 1 : 0);
    for (double v : {e.cost, e.work_rate, e.error_omega_t, e.error_omega_r, e.error_com_height,
                     e.error_azimuth_deg, e.reference_se_omega_t, e.reference_se_omega_r,
                     e.reference_se_com_height, e.reference_se_azimuth_deg})
      s << "," << io::formatCsvNumber(v);
    s << "\n";
  }
  io::writeFileAtomic(path.string(), s.str());
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The markdown table of docs/accuracy.md, one block per state point.
void writeChartTable(const fs::path& path, const std::vector<ChartEntry>& entries, double sigma,
                     const std::string& command) {
  std::ostringstream s;
  s << "<!-- written by: " << command << " -->\n";
  std::string current;
  for (const ChartEntry& e : entries) {
    if (e.point != current) {
      current = e.point;
      s << "\n### " << e.point << " (f = " << io::formatCsvNumber(e.frequency)
        << " Hz, α = " << io::formatCsvNumber(e.alpha_deg) << "°)\n\n"
        << "| setting | cost [wall s / sim s] | work / wall s | Δω_t [rad/s] | Δω_r [rad/s] | Δh "
           "[σ] | "
           "Δazimuth [°] | regime |\n|---|---|---|---|---|---|---|---|\n";
      s << "| reference ±1 SE | | | " << fixed(e.reference_se_omega_t, 3) << " | "
        << fixed(e.reference_se_omega_r, 3) << " | " << fixed(e.reference_se_com_height / sigma, 3)
        << " | " << fixed(e.reference_se_azimuth_deg, 1) << " | |\n";
    }
    s << "| " << e.setting << " | ";
    if (e.status != analysis::RunStatus::Completed) {
      s << fixed(e.cost, 2) << " | | failed: " << nameOf(e.failure_kind) << " | | | | |\n";
      continue;
    }
    char work[32];
    std::snprintf(work, sizeof work, "%.3g", e.work_rate);
    s << fixed(e.cost, 2) << " | " << work << " | " << fixed(e.error_omega_t, 3) << " | "
      << fixed(e.error_omega_r, 3) << " | " << fixed(e.error_com_height / sigma, 3) << " | "
      << fixed(e.error_azimuth_deg, 1) << " | " << (e.same_regime ? "same" : "**differs**")
      << " |\n";
  }
  io::writeFileAtomic(path.string(), s.str());
}

}  // namespace

int chart(const ChartOptions& o) {
  const std::vector<figures::FigureFormat> formats = figureFormats(o.formats);
  const std::vector<ChartPoint> points = chartPoints(o.scenes, o.sets, o.quick);
  const io::Scene base = points.front().load();
  const double duration = o.duration > 0 ? o.duration : (o.quick ? 1.0 : base.run.duration);
  const std::vector<ChartSetting> settings = chartSettings(base, o.reference_factor, o.quick);
  const fs::path out = !o.out_dir.empty()     ? fs::path(o.out_dir)
                       : o.scenes.size() == 1 ? fs::path("output") / base.name / "chart"
                                              : fs::path("output") / "chart";
  std::vector<PointJob> jobs;
  for (const ChartPoint& p : points)
    for (const ChartSetting& s : settings) {
      std::vector<std::string> sets = p.sets;
      sets.insert(sets.end(), {io::setting("engine.record_bottom_hits", true),
                               io::setting("run.duration", duration * s.duration_factor)});
      sets.insert(sets.end(), s.sets.begin(), s.sets.end());
      jobs.push_back(makePointJob(p.scene, sets, out / "runs" / (p.slug + "__" + s.slug)));
      jobs.back().label = s.name;
    }
  MpiSession mpi;
  if (o.progress && mpi.rank() == 0)
    std::fprintf(stderr, "chart: %s x %s in %s\n", counted(points.size(), "state point").c_str(),
                 counted(settings.size(), "setting").c_str(), out.string().c_str());
  const PoolOutcome outcome = runPointJobs({.self = o.self,
                                            .jobs = o.jobs,
                                            .thumbnails = false,
                                            .progress = o.progress,
                                            .what = "chart"},
                                           jobs, mpi);
  if (mpi.rank() != 0) return mpi.broadcast(outcome.completed ? 0 : 130);

  const auto results = jobResults(jobs);
  int code = 0;
  std::vector<ChartEntry> entries;
  for (std::size_t pi = 0; pi < points.size(); ++pi) {
    const auto& reference = results[pi * settings.size()];  // settings.front() is the reference
    if (!reference || reference->status != analysis::RunStatus::Completed) {
      std::fprintf(stderr, "chart: the reference of '%s' %s; its point is left out\n",
                   points[pi].label.c_str(),
                   reference ? ("failed: " + reference->failure).c_str() : "did not run");
      code = 2;
      continue;
    }
    for (std::size_t si = 0; si < settings.size(); ++si)
      if (const auto& r = results[pi * settings.size() + si])
        entries.push_back(compare(points[pi], settings[si], *r, *reference));
  }
  if (!outcome.completed) {
    finishStopCleanup();  // said once: by a forced exit instead, if one got here first
    std::fprintf(
        stderr,
        "chart: interrupted; run the same command again to continue (done runs are kept)\n");
    return mpi.broadcast(130);
  }
  if (entries.empty()) return mpi.broadcast(2);
  writeChartCsv(out / "chart.csv", entries);
  std::string command = "panflow chart";
  for (const std::string& s : o.scenes) command += " " + s;
  if (o.quick) command += " --quick";
  writeChartTable(out / "chart.md", entries, base.sim.material.sigma, command);
  figures::ChartFigureInfo info;
  info.title = "Speed against accuracy: errors against a " +
               io::formatCsvNumber(o.reference_factor) + "x longer exact run";
  info.subtitle = base.name + ": N = " + std::to_string(base.sim.particles) + ", " +
                  io::formatCsvNumber(duration) +
                  " s of drive per run; band: the reference's own ±2 SE";
  info.sigma = base.sim.material.sigma;
  writeFigure(figures::chartFigure(entries, info), out / "chart", formats);
  std::fprintf(stderr, "chart: %s compared; the chart figure, chart.csv and chart.md in %s\n",
               counted(entries.size(), "run").c_str(), out.string().c_str());
  return mpi.broadcast(code);
}

}  // namespace panflow::app
