#include "simulate.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include "export_cmd.hpp"
#include "fidelity.hpp"
#include "memory_owner.hpp"
#include "method.hpp"
#include "panflow/analysis/measures.hpp"
#include "panflow/analysis/regime.hpp"
#include "panflow/core/error.hpp"
#include "panflow/core/version.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/provenance.hpp"
#include "panflow/io/snapshot.hpp"
#include "panflow/sim/engine.hpp"
#include "panflow/sim/initial.hpp"
#include "progress.hpp"
#include "run_budget.hpp"
#include "saved_frames.hpp"
#include "sinks.hpp"
#include "wall_watchdog.hpp"

namespace panflow::app {

namespace {

struct Start {
  sim::ParticleState state;
  double time = 0;
  double drive_start = 0;
};

// Three significant digits, for the numbers of a diagnosis.
std::string approx(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

// Random bed settled from t = 0, or a saved frame continued on its own clock
// and pan phase (run.settle_time does not apply then).
Start initialState(const io::Scene& scene) {
  Start s;
  if (scene.run.randomInitial()) {
    try {
      s.state = sim::makeRandomBed(scene.sim, scene.run.fill_fraction, scene.run.seed);
    } catch (const InputError& e) {
      throw InputError(scene.source + ": " + e.what());  // the placement does not know the file
    }
    s.drive_start = scene.sim.pan.drive_start;
    return s;
  }
  std::optional<io::SnapshotReader> opened;
  try {
    opened.emplace(scene.run.initial);
  } catch (const InputError& e) {
    throw InputError(scene.source + ": run.initial = " + io::tomlQuote(scene.run.initial) + ": " +
                     e.what());
  }
  io::SnapshotReader& reader = *opened;
  if (reader.header().particle_count != static_cast<std::uint64_t>(scene.sim.particles))
    throw InputError(scene.source + ": run.initial = \"" + scene.run.initial + "\" holds " +
                     std::to_string(reader.header().particle_count) +
                     " particles but physics.particles = " + std::to_string(scene.sim.particles) +
                     "; set physics.particles to match the snapshot");
  if (reader.frameCount() == 0)
    throw InputError(scene.source + ": run.initial = \"" + scene.run.initial + "\" has no frames");
  io::checkSnapshotMatchesScene(reader.header(), scene.run.initial, scene.sim, scene.source,
                                io::SnapshotMatch::bed);
  const long last = static_cast<long>(reader.frameCount()) - 1;
  const long index = scene.run.initial_frame < 0 ? last : scene.run.initial_frame;
  if (index > last)
    throw InputError(scene.source + ": run.initial_frame = " + std::to_string(index) +
                     " but the snapshot has frames 0.." + std::to_string(last));
  sim::Frame f = reader.read(static_cast<std::size_t>(index));
  checkFrameFitsScene(f, scene,
                      scene.source + ": run.initial = " + io::tomlQuote(scene.run.initial) +
                          ", frame " + std::to_string(index));
  s.state = {std::move(f.position), std::move(f.velocity), std::move(f.spin)};
  s.time = f.time;
  s.drive_start = f.time - f.drive_time;
  return s;
}

std::string num(double x) {
  std::ostringstream o;
  o.precision(10);
  o << x;
  return o.str();
}

std::string quoted(const std::string& s) {
  return io::tomlQuote(s);
}

}  // namespace

namespace {

constexpr int kBlocks = 10;
using analysis::BlockStats;
using analysis::RunStatus;

BlockStats blockStats(const std::vector<double>& series, int blocks) {
  if (static_cast<int>(series.size()) < 2 * blocks) blocks = static_cast<int>(series.size()) / 2;
  if (blocks < 2) return {std::nan(""), std::nan(""), 0};
  return analysis::blockAverage(series, blocks);
}

}  // namespace

RunRecord runRecord(const PeriodSink& periods, const SnapshotSink& snapshots) {
  RunRecord r;
  r.series.omega_t = periods.omega_t_series;
  r.series.omega_r = periods.omega_r_series;
  r.series.radial_zones = periods.zone_series;
  for (const analysis::BedStatistics& b : snapshots.bed) {
    r.com_height.push_back(b.com_height), r.height_spread.push_back(b.height_spread);
    r.series.far_fraction.push_back(b.far_fraction);
    r.series.granular_temperature.push_back(b.granular_temperature);
  }
  r.omega_t_instant = snapshots.omega_t.mean();
  r.omega_r_instant = snapshots.omega_r.mean();
  return r;
}

namespace {
// One measure's block statistics per run, combined over the runs
// (regime.hpp combineReplicas); NaN when a run is too short.
template <typename Pick>
BlockStats replicaStats(const std::vector<RunRecord>& runs, Pick pick) {
  std::vector<BlockStats> per_run;
  for (const RunRecord& r : runs) {
    const BlockStats b = blockStats(pick(r), kBlocks);
    if (b.blocks == 0) return b;
    per_run.push_back(b);
  }
  return analysis::combineReplicas(per_run);
}
}  // namespace

// Means with block standard errors (combined over the replicas) and the
// regime (regime.hpp) of the averaging window.
analysis::StatePointResult statePoint(const sim::SimConfig& config,
                                      const std::vector<RunRecord>& runs) {
  analysis::StatePointResult p;
  p.frequency = config.pan.frequency;
  p.alpha_deg = io::sceneDegrees(config.pan.phase_shift);
  p.replicas = static_cast<double>(runs.size());
  int periods = std::numeric_limits<int>::max(), samples = periods;
  double instant_t = 0, instant_r = 0;
  for (const RunRecord& r : runs) {
    periods = std::min(periods, static_cast<int>(r.series.omega_t.size()));
    samples = std::min(samples, static_cast<int>(r.series.far_fraction.size()));
    instant_t += r.omega_t_instant / runs.size(), instant_r += r.omega_r_instant / runs.size();
  }
  p.periods = periods;
  p.omega_t_instant = instant_t;
  p.omega_r_instant = instant_r;
  const double g_sigma = config.material.gravity * config.material.sigma;
  const BlockStats c = replicaStats(runs, [](const RunRecord& r) { return r.com_height; });
  const BlockStats T =
      replicaStats(runs, [](const RunRecord& r) { return r.series.granular_temperature; });
  p.com_height = c.mean, p.com_height_se = c.standard_error;
  p.height_spread = replicaStats(runs, [](const RunRecord& r) { return r.height_spread; }).mean;
  p.granular_temperature = T.mean, p.granular_temperature_se = T.standard_error;
  p.temperature_g_sigma = T.mean / g_sigma, p.temperature_g_sigma_se = T.standard_error / g_sigma;
  auto take = [&p](const BlockStats& wt, const BlockStats& wr, const BlockStats& f) {
    p.omega_t = wt.mean, p.omega_t_se = wt.standard_error, p.omega_t_replica_se = wt.replica_se;
    p.omega_r = wr.mean, p.omega_r_se = wr.standard_error, p.omega_r_replica_se = wr.replica_se;
    p.far_fraction = f.mean, p.far_fraction_se = f.standard_error;
  };
  const int blocks = std::min({kBlocks, periods / 2, samples / 2});
  if (blocks < 2) {
    take(replicaStats(runs, [](const RunRecord& r) { return r.series.omega_t; }),
         replicaStats(runs, [](const RunRecord& r) { return r.series.omega_r; }),
         replicaStats(runs, [](const RunRecord& r) { return r.series.far_fraction; }));
    p.reason = "not classified: " + std::to_string(periods) + " pan periods and " +
               std::to_string(samples) +
               " bed samples after the transient; need at least 4 of each (run longer)";
    return p;
  }
  // The classifier's block averages are the reported ones, so the summary
  // and the reason quote the same numbers.
  analysis::ClassifierOptions options;
  options.blocks = blocks;
  options.has_lid = config.pan.has_lid;
  options.temperature_scale = g_sigma;
  std::vector<analysis::RunSeries> series;
  for (const RunRecord& r : runs) series.push_back(r.series);
  const analysis::Classification k = analysis::classify(series, options);
  take(k.omega_t, k.omega_r, k.far_fraction);
  p.regime = k.regime;
  p.tangential = k.tangential;
  p.radial = k.radial;
  p.confidence = k.confidence;
  p.reason = k.reason;
  p.gas_margin = k.gas_margin, p.fluid_margin = k.fluid_margin;
  p.radial_margin = k.radial_margin, p.two_roll_margin = k.two_roll_margin;
  if (k.zones[0][0].blocks > 0) {
    double* zone[3][2][2] = {{{&p.v_radial_lower_inner, &p.v_radial_lower_inner_se},
                              {&p.v_radial_lower_outer, &p.v_radial_lower_outer_se}},
                             {{&p.v_radial_middle_inner, &p.v_radial_middle_inner_se},
                              {&p.v_radial_middle_outer, &p.v_radial_middle_outer_se}},
                             {{&p.v_radial_upper_inner, &p.v_radial_upper_inner_se},
                              {&p.v_radial_upper_outer, &p.v_radial_upper_outer_se}}};
    for (int l = 0; l < 3; ++l)
      for (int r = 0; r < 2; ++r)
        *zone[l][r][0] = k.zones[l][r].mean, *zone[l][r][1] = k.zones[l][r].standard_error;
  }
  return p;
}

namespace {

// What the initial bed and the engine allocate in proportion to, for an
// out-of-memory message (memory_owner.hpp).
std::string bedDescription(const io::Scene& scene) {
  return scene.source +
         ": the initial bed (physics.particles = " + std::to_string(scene.sim.particles) +
         (scene.run.randomInitial() ? std::string(")")
                                    : ", run.initial = " + io::tomlQuote(scene.run.initial) + ")");
}

std::string engineDescription(const io::Scene& scene) {
  const sim::SimConfig& c = scene.sim;
  const double sigma = c.material.sigma;
  return scene.source + ": the " + (scene.method == io::Method::Dem ? "DEM" : "event-driven") +
         " engine for physics.particles = " + std::to_string(c.particles) +
         " in a pan of physics.pan_radius = " + num(c.pan.radius / sigma) +
         " sigma, physics.orbit_radius = " + num(c.pan.orbit_radius / sigma) + " sigma, " +
         (c.pan.has_lid ? "physics.lid_height = " + num(c.pan.lid_height / sigma) + " sigma"
                        : std::string("no lid")) +
         " (its cell grid: engine.cell_factor = " + num(c.engine.cell_factor) + ")";
}

}  // namespace

namespace {
// The frames still to draw of the run's movie, if it has one.
FrameSink::Backlog backlog(const std::vector<FrameSink*>& sinks) {
  for (const FrameSink* sink : sinks)
    if (const FrameSink::Backlog b = sink->backlog(); b.total > 0) return b;
  return {};
}

constexpr std::size_t kSummaryReserveBytes = 64 << 10;  // a summary is about 2 kB
}  // namespace

std::string wallTimeExceeded(double wall, double limit, double fraction_done, double t,
                             double t_end) {
  const std::string where = " at t = " + approx(t) + " s of " + approx(t_end) + " s";
  if (wall > limit)
    return failureText(FailureKind::Budget, "wall time: the run took " + approx(wall) +
                                                " s, more than its limit of " + approx(limit) +
                                                " s," + where);
  // On course to need twice the limit, seen over a tenth of it (at most a
  // minute): stop now rather than at the limit.
  if (wall > std::min(60.0, 0.1 * limit) && fraction_done > 0 && wall / fraction_done > 2 * limit)
    return failureText(FailureKind::Budget,
                       "wall time: at this pace the run needs about " +
                           approx(wall / fraction_done) + " s (" + approx(wall) +
                           " s for the first " + approx(100 * fraction_done) +
                           " %), more than twice its limit of " + approx(limit) + " s," + where);
  return "";
}

double transientTime(const io::Scene& scene) {
  return std::min(2.0, 0.5 * scene.run.duration);
}

RunPlan::ForcedStopSummary::~ForcedStopSummary() {
  if (active) clearForcedStopSummary();
}

RunPlan planRun(const io::Scene& input_scene, const std::string& out_dir) {
  namespace fs = std::filesystem;
  RunPlan plan;
  plan.scene = applyFidelity(input_scene, plan.fidelity);
  const io::Scene& scene = plan.scene;
  checkRunBudget(scene);
  plan.out_dir = out_dir.empty() ? fs::path("output") / scene.name : fs::path(out_dir);
  const fs::path& out = plan.out_dir;
  // Earlier outputs stay until each new file is complete (never deleted up
  // front: a killed rerun must not destroy a complete earlier run); the
  // summary lists which files this run wrote.
  io::claimOutputFolder(
      out.string(), {"scene.resolved.toml", "measures.csv", "period_measures.csv", "snapshots.pfs",
                     "summary.toml", "movie.mp4", "poster.png", "trajectory.extxyz",
                     "trajectory.lammpstrj", "trajectory.pvd", "trajectory"});

  plan.resolved_scene = io::resolvedSceneToml(scene);
  io::writeFileAtomic((out / "scene.resolved.toml").string(), plan.resolved_scene);
  plan.started = fs::last_write_time(out / "scene.resolved.toml");
  // If the run has to be stopped from outside (interrupt.hpp) a short summary
  // says so.
  const std::string summary_path = (out / "summary.toml").string();
  plan.summary_file = std::make_unique<io::AtomicFile>(summary_path);
  plan.summary_file->reserve(kSummaryReserveBytes);
  setForcedStopSummary(summary_path,
                       "# panflow run summary (" + scene.name + ")\nstatus = \"interrupted\"\n" +
                           "failure = \"stopped by SIGINT/SIGTERM inside a computation that "
                           "could not stop at a frame\"\nscene = " +
                           quoted(scene.source) + "\n");

  Start start = allocatingFor(bedDescription(scene), [&] { return initialState(scene); });
  plan.initial = std::move(start.state);
  plan.config = scene.sim;
  plan.config.pan.drive_start = start.drive_start;
  plan.t0 = start.time;
  plan.t_end =
      (scene.run.randomInitial() ? plan.config.pan.drive_start : plan.t0) + scene.run.duration;
  // M4 protocol: at least 2 s of drive before averaging (half the run if shorter).
  plan.transient = transientTime(scene);
  plan.scene_hash = io::sceneHash(plan.resolved_scene);
  io::setSceneHash(plan.scene_hash);  // the movie and poster of `run` carry it too
  return plan;
}

namespace {

// The sinks every run has: measures.csv and snapshots.pfs at the snapshot
// times, period_measures.csv at the period marks, the trajectory and the
// contact zone if the scene asks for them.
struct MeasureSinks {
  explicit MeasureSinks(const RunPlan& plan);
  MeasureSinks(const MeasureSinks&) = delete;
  MeasureSinks& operator=(const MeasureSinks&) = delete;

  sim::PanKinematics kinematics;  // before the sinks that keep a reference to it
  SnapshotSink snapshots;
  PeriodSink periods;
  std::unique_ptr<TrajectorySink> trajectory;
  std::unique_ptr<ContactZoneSink> contact_zone;
};

std::unique_ptr<io::SnapshotWriter> snapshotWriter(const RunPlan& plan) {
  if (!plan.scene.output.snapshots) return nullptr;
  const sim::SimConfig& config = plan.config;
  io::SnapshotHeader h;
  h.particle_count = static_cast<std::uint64_t>(config.particles);
  h.sigma = config.material.sigma;
  h.mass = config.material.mass;
  h.frequency = config.pan.frequency;
  h.phase_shift = config.pan.phase_shift;
  h.tilt = config.pan.tilt;
  h.orbit_radius = config.pan.orbit_radius;
  h.pan_radius = config.pan.radius;
  h.scene_text = plan.resolved_scene;
  return std::make_unique<io::SnapshotWriter>((plan.out_dir / "snapshots.pfs").string(), h);
}

std::unique_ptr<io::CsvWriter> measuresCsv(const RunPlan& plan, const char* name,
                                           std::vector<std::string> columns) {
  if (!plan.scene.output.measures) return nullptr;
  return std::make_unique<io::CsvWriter>((plan.out_dir / name).string(), std::move(columns),
                                         io::provenanceLine(plan.scene_hash));
}

MeasureSinks::MeasureSinks(const RunPlan& plan)
    : kinematics(plan.config.pan),
      snapshots(plan.t0, plan.scene.run.snapshot_interval,
                analysis::MeasureGeometry::fromConfig(plan.config), kinematics, plan.transient,
                measuresCsv(plan, "measures.csv", SnapshotSink::csvColumns()), snapshotWriter(plan),
                plan.scene.output.snapshot_stride),
      periods(plan.t0, plan.config.pan.drive_start, kinematics.period(),
              analysis::MeasureGeometry::fromConfig(plan.config), plan.transient,
              measuresCsv(plan, "period_measures.csv", PeriodSink::csvColumns())) {
  const io::Scene& scene = plan.scene;
  const double dt = scene.run.snapshot_interval;
  snapshots.stats_stride = std::max(1L, std::lround(0.01 / dt));
  if (const auto format = io::trajectoryFormatFromName(scene.output.trajectory))
    trajectory = std::make_unique<TrajectorySink>(
        plan.t0, dt, scene.output.snapshot_stride,
        io::makeTrajectoryWriter(*format, plan.out_dir, "trajectory",
                                 trajectoryInfo(scene, io::provenanceLine(plan.scene_hash))));
  if (plan.config.engine.record_bottom_hits && std::isfinite(kinematics.period()))
    contact_zone =
        std::make_unique<ContactZoneSink>(plan.config.pan.drive_start, kinematics.omega(),
                                          plan.config.pan.drive_start + plan.transient);
}

// How the frame loop ended.
struct FramesRun {
  RunStatus status = RunStatus::Completed;
  std::string failure;                      // "[kind] diagnosis" when failed
  std::optional<FailureKind> failure_kind;  // set when failed
  bool output_failed = false;
  double t_reached = 0, wall_seconds = 0;
  // Until the method stopped: the movie may draw its queued frames for a
  // while after it (the events per second are the method's).
  double method_seconds = 0;
  sim::EventCounts counts;
  std::unique_ptr<SimulationMethod> method;  // null if it could not be made
};

// Advances the method to each time a sink asks for and hands it the frame,
// until t_end, a stop request, the work or wall-time budget, or a failure;
// then waits for the sinks' own work and commits them if the run completed.
FramesRun runFrames(const RunPlan& plan, const std::vector<FrameSink*>& sinks,
                    const RunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const io::Scene& scene = plan.scene;
  const sim::SimConfig& config = plan.config;
  const double t0 = plan.t0, t_end = plan.t_end;
  FramesRun run;
  RunStatus& status = run.status;
  std::string& failure = run.failure;
  // The wall-time limit: derived from the scene's estimate unless given.
  const RunEstimate estimate = estimateRun(scene);
  const double wall_limit = options.wall_limit > 0 ? options.wall_limit : estimate.wall_limit;
  // What the diagnosis says about the limit, and what to do.
  const std::string limit_text =
      options.wall_limit > 0
          ? "the limit given by --wall-limit " + approx(wall_limit) + " s; " + estimate.text +
                "): raise --wall-limit or shorten the run"
          : estimate.text +
                "): the scene needs far more work than its estimate; check the values that set "
                "the event rate (physics.gravity, physics.sigma, drive.frequency, "
                "physics.particles), or give --wall-limit SECONDS";
  std::atomic<double> reached_atomic{t0};
  const auto wall_start = Clock::now();
  sim::EventCounts& counts = run.counts;
  double& t_reached = run.t_reached;
  t_reached = t0;
  Progress progress(scene.name, t_end - t0, options.progress);
  // A frame longer than the limit: stopped from outside, after a grace for
  // the loop's own check to come first.
  const double grace = std::clamp(0.05 * wall_limit, 5.0, 60.0);
  const auto forced_failure = [&] {
    return failureText(FailureKind::Budget, "wall time: the engine was still between two frames " +
                                                approx(grace) + " s after the wall-time limit of " +
                                                approx(wall_limit) +
                                                " s, at t = " + approx(reached_atomic.load()) +
                                                " s of " + approx(t_end) + " s (" + limit_text);
  };
  const WallWatchdog wall_watchdog(
      wall_limit, grace,
      [&] {
        return "# panflow run summary (" + scene.name +
               ")\nstatus = \"failed\"\nfailure = " + quoted(forced_failure()) +
               "\nscene = " + quoted(scene.source) + "\n";
      },
      forced_failure);
  try {
    run.method = allocatingFor(engineDescription(scene), [&] {
      return SimulationMethod::make(scene, config, plan.initial, t0);
    });
    SimulationMethod& engine = *run.method;
    const double eps = 1e-12 * std::max(1.0, std::abs(t_end));
    for (;;) {
      if (stopRequested()) {
        status = RunStatus::Interrupted;
        break;
      }
      double t = INFINITY;
      for (const FrameSink* sink : sinks) t = std::min(t, sink->nextTime());
      if (t > t_end + eps) break;
      engine.advanceTo(std::max(t, engine.time()));
      const sim::Frame frame = engine.takeFrame();
      // A sink working behind the engine (the movie) reports its failure at
      // the next frame, whether or not that frame is its own.
      for (FrameSink* sink : sinks) {
        if (sink->nextTime() <= t || sink->everyFrame()) sink->consume(frame);
        sink->rethrowFailure();
      }
      t_reached = frame.time;
      reached_atomic.store(t_reached);
      counts = frame.counts;
      progress.update(t_reached - t0, counts.total(), backlog(sinks));
      // The budget holds during the run too: the up-front estimate is a
      // lower bound, and a dense bed can need far more than it.
      const double work_budget = scene.method == io::Method::Dem ? kMaxDemSteps : kMaxEvents;
      if (static_cast<double>(engine.work()) > work_budget) {
        status = RunStatus::Failed;
        run.failure_kind = FailureKind::Budget;
        failure = failureText(
            FailureKind::Budget,
            "the run used more than " + num(work_budget) +
                (scene.method == io::Method::Dem ? " time steps" : " events") +
                " by t = " + num(t_reached) + " s, " + num((t_reached - t0) / (t_end - t0) * 100) +
                "% of the way (the run budget); shorten run.duration or reduce physics.particles");
        break;
      }
      if (const std::string over =
              wallTimeExceeded(std::chrono::duration<double>(Clock::now() - wall_start).count(),
                               wall_limit, (t_reached - t0) / (t_end - t0), t_reached, t_end);
          !over.empty()) {
        status = RunStatus::Failed;
        run.failure_kind = FailureKind::Budget;
        failure = over + " (" + limit_text;
        break;
      }
    }
    // The movie may still be drawing and encoding its queued frames.
    run.method_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
    progress.methodDone();
    // The wall-time limit holds meanwhile too: the movie's queue can hold a
    // whole movie window, drawn long after the engine stopped.
    for (FrameSink* sink : sinks)
      while (status == RunStatus::Completed && !sink->waitDone(0.2)) {
        if (stopRequested()) status = RunStatus::Interrupted;
        const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
        if (status == RunStatus::Completed && wall > wall_limit) {
          status = RunStatus::Failed;
          run.failure_kind = FailureKind::Budget;
          failure = wallTimeExceeded(wall, wall_limit, 1, t_reached, t_end) +
                    ", the movie still drawing its queued frames (" + limit_text;
        }
        progress.update(t_reached - t0, counts.total(), backlog(sinks));
      }
    if (status == RunStatus::Completed) {
      progress.update(t_reached - t0, counts.total(), backlog(sinks));  // the finished state
      for (FrameSink* sink : sinks) sink->commit();
    }
  } catch (const PhysicsError& e) {
    status = RunStatus::Failed;
    run.failure_kind = e.kind();
    failure = failureText(e.kind(), e.what());
    if (e.kind() == FailureKind::Storm && config.material.tc_time == 0 &&
        failure.find("physics.tc_time") == std::string::npos)
      failure +=
          " Note: physics.tc_time = 0 turns the TC model off; without it inelastic collapse "
          "(ever more frequent collisions in a resting cluster) can stop the run: set "
          "physics.tc_time (default 2e-6 s).";
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {  // an output could not be written (disk full, ...)
    status = RunStatus::Failed;
    run.failure_kind = FailureKind::Output;
    failure = failureText(FailureKind::Output, e.what());
    run.output_failed = true;
  }
  progress.finish();
  run.wall_seconds = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (!(run.method_seconds > 0)) run.method_seconds = run.wall_seconds;  // stopped early
  return run;
}

// The run as a state point (analysis terms): its measures and regime, its
// status, failure and cost.
analysis::StatePointResult summariseRun(const RunPlan& plan, const RunRecord& record,
                                        const MeasureSinks& measures, const FramesRun& run) {
  analysis::StatePointResult point = statePoint(plan.config, {record});
  if (measures.contact_zone) {
    point.contact_azimuth_deg = measures.contact_zone->azimuthDeg();
    point.contact_azimuth_se_deg = measures.contact_zone->azimuthSeDeg();
  }
  point.status = run.status == RunStatus::Completed ? RunStatus::Completed : RunStatus::Failed;
  point.failure = run.failure;
  point.failure_kind = run.failure_kind;
  point.simulated_time = run.t_reached - plan.t0;
  point.wall_seconds = run.wall_seconds;
  // Work: events (event-driven) or time steps (DEM).
  point.events = static_cast<double>(run.method ? run.method->work() : run.counts.total());
  return point;
}

// summary.toml of one run (docs/outputs.md).
std::string runSummaryText(const RunPlan& plan, const FramesRun& run,
                           const analysis::StatePointResult& point, bool has_contact_zone) {
  namespace fs = std::filesystem;
  const io::Scene& scene = plan.scene;
  const sim::EventCounts& counts = run.counts;
  const double simulated = point.simulated_time, wall_seconds = run.wall_seconds;
  std::ostringstream s;
  s << "# panflow run summary (" << scene.name << ")\n";
  s << "status = " << io::tomlQuote(analysis::nameOf(run.status)) << "\n";
  if (!run.failure.empty()) s << "failure = " << quoted(run.failure) << "\n";
  s << "scene = " << quoted(scene.source) << "\n";
  s << "simulated_time = " << num(simulated) << "  # s, from t = " << num(plan.t0) << "\n";
  s << "drive_start = " << num(plan.config.pan.drive_start) << "  # s\n";
  s << "wall_time = " << num(wall_seconds) << "  # s\n";
  s << "wall_seconds_per_simulated_second = " << num(simulated > 0 ? wall_seconds / simulated : 0)
    << "\n";
  s << "events = " << counts.total() << "\n";
  s << "events_per_wall_second = " << num(wall_seconds > 0 ? counts.total() / wall_seconds : 0)
    << "\n";
  s << "stale_predictions = " << counts.stale << "\n";
  s << "tc_elastic_collisions = " << counts.tc_elastic
    << "  # made elastic by the TC model (physics.tc_time)\n";
  if (run.method) s << run.method->summary();
  if (plan.fidelity.applied)
    s << "fidelity_choice = " << quoted(plan.fidelity.setting)
      << "\nfidelity_reason = " << quoted(plan.fidelity.reason) << "\n";
  s << "\n[events_by_kind]\n";
  for (int kind = 0; kind < sim::kEventKinds; ++kind)
    s << sim::eventKindName(static_cast<sim::EventKind>(kind)) << " = " << counts.by_kind[kind]
      << "\n";
  s << "\n[measures]  # means after " << num(plan.transient)
    << " s of drive (docs/model.md M4 protocol)\n";
  s << "# means and standard errors from " << kBlocks
    << " block averages (errors that allow for correlation between samples)\n";
  s << "# period-averaged: displacement over one pan period / period (docs/model.md M5; classify "
       "with these)\n";
  s << "omega_t_period = " << num(point.omega_t) << "  # rad/s, +- " << num(point.omega_t_se)
    << " (" << point.periods << " periods)\n";
  s << "omega_r_period = " << num(point.omega_r) << "  # rad/s, +- " << num(point.omega_r_se)
    << "\n";
  s << "# instantaneous lab-frame velocities (include the orbit with the pan: spurious omega_r)\n";
  s << "omega_t_instant = " << num(point.omega_t_instant) << "  # rad/s\n";
  s << "omega_r_instant = " << num(point.omega_r_instant) << "  # rad/s\n";
  s << "com_height = " << num(point.com_height) << "  # m above the bottom plane, +- "
    << num(point.com_height_se) << "\n";
  s << "height_spread = " << num(point.height_spread)
    << "  # m, standard deviation of centre heights\n";
  s << "far_fraction = " << num(point.far_fraction) << "  # +- " << num(point.far_fraction_se)
    << ", particles more than 2 H above the bottom\n";
  s << "granular_temperature = " << num(point.granular_temperature) << "  # m^2/s^2, +- "
    << num(point.granular_temperature_se) << "\n";
  if (has_contact_zone)
    s << "contact_azimuth = " << num(point.contact_azimuth_deg)
      << "  # deg, contact-zone direction (first harmonic of the bottom impulses) relative to "
         "omega t, +- "
      << num(point.contact_azimuth_se_deg) << "\n";
  // Which files in the folder are this run's: earlier outputs are kept until
  // replaced, so a failed rerun says which ones are left from before.
  {
    std::string written, earlier;
    for (const char* name : {"scene.resolved.toml", "measures.csv", "period_measures.csv",
                             "snapshots.pfs", "movie.mp4", "poster.png", "clip.mp4",
                             "trajectory.extxyz", "trajectory.lammpstrj", "trajectory.pvd"}) {
      std::error_code ec;
      const auto when = fs::last_write_time(plan.out_dir / name, ec);
      if (ec) continue;
      std::string& list = when >= plan.started ? written : earlier;
      list += (list.empty() ? "" : ", ") + quoted(name);
    }
    s << "outputs_written = [" << written << "]  # by this run, besides this summary\n";
    if (!earlier.empty())
      s << "outputs_from_an_earlier_run = [" << earlier << "]  # not replaced by this run\n";
  }
  s << "\n[classification]  # docs/model.md M5 regimes; criterion in docs/sweep.md\n";
  s << "regime = " << io::tomlQuote(analysis::nameOf(point.regime)) << "\n";
  s << "tangential = " << io::tomlQuote(analysis::nameOf(point.tangential))
    << "  # with / against the pan's rotation\n";
  s << "radial = " << io::tomlQuote(analysis::nameOf(point.radial))
    << "  # outward / inward along the top surface\n";
  s << "confidence = " << num(point.confidence)
    << "  # standard errors past the deciding threshold\n";
  s << "reason = " << quoted(point.reason) << "\n";
  s << "# the tests' margins in standard errors (positive: passed; docs/sweep.md)\n";
  s << "gas_margin = " << num(point.gas_margin) << "\n";
  s << "fluid_margin = " << num(point.fluid_margin) << "  # granular temperature "
    << num(point.temperature_g_sigma) << " g sigma\n";
  s << "radial_margin = " << num(point.radial_margin) << "\n";
  s << "two_roll_margin = " << num(point.two_roll_margin) << "\n";
  s << "\n[provenance]  # what made these outputs (docs/outputs.md)\n";
  s << "version = " << quoted(version()) << "\n";
  s << "command = " << quoted(io::commandLine()) << "\n";
  s << "scene_hash = " << quoted(plan.scene_hash) << "  # FNV-1a 64 of scene.resolved.toml\n";
  return s.str();
}

// Writes summary.toml into the room planRun reserved; false (and the summary
// on stderr) if it cannot be written. Until it is written a forced stop
// (interrupt.hpp) leaves the same text: the commit's fsync can take long
// on a busy disk, and the forced stop removes the temp file.
bool writeRunSummary(RunPlan& plan, const std::string& text) {
  updateForcedStopSummary(text);
  try {
    plan.summary_file->write(text);
    plan.summary_file->commit();
    clearForcedStopSummary();
    return true;
  } catch (const Error& e) {
    std::fprintf(stderr, "panflow: cannot write %s (%s); the summary follows:\n%s",
                 plan.summary_file->path().c_str(), e.what(), text.c_str());
    return false;
  }
}

}  // namespace

RunOutcome runPlanned(RunPlan& plan, FrameSinks own_sinks, const RunOptions& options) {
  const io::Scene& scene = plan.scene;
  MeasureSinks measures(plan);
  std::vector<FrameSink*> sinks{&measures.snapshots, &measures.periods};
  if (measures.trajectory) sinks.push_back(measures.trajectory.get());
  if (measures.contact_zone) sinks.push_back(measures.contact_zone.get());
  for (const std::unique_ptr<FrameSink>& sink : own_sinks)
    if (sink) sinks.push_back(sink.get());

  // Told before the run, not only by its wall time (run_budget.hpp).
  if (options.summary_line)
    if (const std::string warning = restWarning(scene); !warning.empty())
      std::fprintf(stderr, "%s\n", warning.c_str());
  FramesRun run = runFrames(plan, sinks, options);

  RunOutcome outcome;
  outcome.status = run.status;
  outcome.record = runRecord(measures.periods, measures.snapshots);
  outcome.point = summariseRun(plan, outcome.record, measures, run);
  const bool summary_written = writeRunSummary(
      plan, runSummaryText(plan, run, outcome.point, measures.contact_zone != nullptr));
  outcome.first_mark = std::move(measures.periods.first_mark);
  outcome.last_mark = std::move(measures.periods.last_mark);

  if (options.summary_line)
    std::fprintf(
        stderr, "%s: %s after %.4g s simulated, %.4g s wall (%.3g M %s/s); outputs in %s\n",
        scene.name.c_str(), std::string(analysis::nameOf(run.status)).c_str(),
        outcome.point.simulated_time, run.wall_seconds,
        run.method_seconds > 0 ? outcome.point.events / run.method_seconds / 1e6 : 0.0,
        scene.method == io::Method::Dem ? "time steps" : "events", plan.out_dir.string().c_str());
  if (!run.failure.empty()) std::fprintf(stderr, "%s\n", run.failure.c_str());
  if (run.output_failed || !summary_written)
    outcome.exit_code = 1;
  else if (run.status == RunStatus::Failed)
    outcome.exit_code = 2;
  else if (run.status == RunStatus::Interrupted)
    outcome.exit_code = 130;
  return outcome;
}

RunOutcome simulate(const io::Scene& scene, const std::string& out_dir, const RunOptions& options) {
  RunPlan plan = planRun(scene, out_dir);
  return runPlanned(plan, {}, options);
}

RunOutcome simulateReplicas(const io::Scene& scene, const std::string& out_dir,
                            const RunOptions& options, int replicas,
                            const std::function<FrameSinks(const RunPlan&)>& first_replica_sinks) {
  namespace fs = std::filesystem;
  if (replicas < 1)
    throw InputError("--replicas " + std::to_string(replicas) + ": must be at least 1");
  const fs::path out = out_dir.empty() ? fs::path("output") / scene.name : fs::path(out_dir);
  std::vector<std::string> names{"summary.toml"};
  for (int k = 1; k <= replicas; ++k) names.push_back("replica-" + std::to_string(k));
  io::claimOutputFolder(out.string(), names);

  std::vector<RunRecord> records;
  std::vector<RunOutcome> results(static_cast<std::size_t>(replicas));
  RunStatus status = RunStatus::Completed;
  std::string failure;
  int code = 0;
  double wall = 0, simulated = 0, work = 0;
  std::ostringstream runs;
  for (int k = 0; k < replicas && status == RunStatus::Completed; ++k) {
    io::Scene replica = scene;
    replica.run.seed = scene.run.seed + static_cast<std::uint64_t>(k);
    RunPlan plan = planRun(replica, (out / ("replica-" + std::to_string(k + 1))).string());
    // A movie or clip of the first seed only.
    FrameSinks own_sinks = k == 0 && first_replica_sinks ? first_replica_sinks(plan) : FrameSinks{};
    results[k] = runPlanned(plan, std::move(own_sinks), options);
    const RunOutcome& r = results[k];
    code = r.exit_code;
    runs << (k ? ", " : "") << "{ folder = " << quoted("replica-" + std::to_string(k + 1))
         << ", seed = " << replica.run.seed
         << ", status = " << io::tomlQuote(analysis::nameOf(r.status)) << " }";
    wall += r.point.wall_seconds, simulated += r.point.simulated_time, work += r.point.events;
    if (r.status != RunStatus::Completed) {
      status = r.status == RunStatus::Interrupted ? RunStatus::Interrupted : RunStatus::Failed;
      failure =
          "replica " + std::to_string(k + 1) + " (seed " + std::to_string(replica.run.seed) +
          "): " +
          (r.point.failure.empty() ? std::string(analysis::nameOf(r.status)) : r.point.failure);
      break;
    }
    records.push_back(r.record);
  }

  analysis::StatePointResult point;
  if (status == RunStatus::Completed) {
    point = statePoint(scene.sim, records);
  } else {
    point.frequency = scene.sim.pan.frequency;
    point.alpha_deg = io::sceneDegrees(scene.sim.pan.phase_shift);
    point.replicas = replicas;
  }
  point.status = status == RunStatus::Completed ? RunStatus::Completed : RunStatus::Failed;
  point.failure = failure;
  // The combined diagnosis starts with the replica, not a "[kind]": as when
  // the point file is read back, its kind is the generic one.
  if (status != RunStatus::Completed) point.failure_kind = FailureKind::Failed;
  point.wall_seconds = wall, point.simulated_time = simulated, point.events = work;

  std::ostringstream s;
  s << "# panflow run summary (" << scene.name << "): " << replicas
    << " replicas of one state point, combined (docs/sweep.md)\n";
  s << "status = " << io::tomlQuote(analysis::nameOf(status)) << "\n";
  if (!failure.empty()) s << "failure = " << quoted(failure) << "\n";
  s << "scene = " << quoted(scene.source) << "\n";
  s << "replicas = " << replicas << "\n";
  s << "runs = [" << runs.str() << "]  # each folder holds that seed's own outputs\n";
  s << "simulated_time = " << num(simulated) << "  # s, all replicas\n";
  s << "wall_time = " << num(wall) << "  # s, all replicas\n";
  s << "\n[measures]  # the replicas' means; errors max(sd of the means / sqrt(K), the "
       "within-run block errors combined)\n";
  s << "omega_t_period = " << num(point.omega_t) << "  # rad/s, +- " << num(point.omega_t_se)
    << " (seed-to-seed part " << num(point.omega_t_replica_se) << ")\n";
  s << "omega_r_period = " << num(point.omega_r) << "  # rad/s, +- " << num(point.omega_r_se)
    << " (seed-to-seed part " << num(point.omega_r_replica_se) << ")\n";
  s << "omega_t_instant = " << num(point.omega_t_instant) << "  # rad/s\n";
  s << "omega_r_instant = " << num(point.omega_r_instant) << "  # rad/s\n";
  s << "com_height = " << num(point.com_height) << "  # m above the bottom plane, +- "
    << num(point.com_height_se) << "\n";
  s << "height_spread = " << num(point.height_spread) << "  # m\n";
  s << "far_fraction = " << num(point.far_fraction) << "  # +- " << num(point.far_fraction_se)
    << "\n";
  s << "granular_temperature = " << num(point.granular_temperature) << "  # m^2/s^2, +- "
    << num(point.granular_temperature_se) << "\n";
  s << "\n[classification]  # docs/model.md M5 regimes; criterion in docs/sweep.md\n";
  s << "regime = " << io::tomlQuote(analysis::nameOf(point.regime)) << "\n";
  s << "tangential = " << io::tomlQuote(analysis::nameOf(point.tangential)) << "\n";
  s << "radial = " << io::tomlQuote(analysis::nameOf(point.radial)) << "\n";
  s << "confidence = " << num(point.confidence) << "\n";
  s << "reason = " << quoted(point.reason) << "\n";
  s << "gas_margin = " << num(point.gas_margin) << "\n";
  s << "fluid_margin = " << num(point.fluid_margin) << "\n";
  s << "radial_margin = " << num(point.radial_margin) << "\n";
  s << "two_roll_margin = " << num(point.two_roll_margin) << "\n";
  s << "\n[provenance]  # what made these outputs (docs/outputs.md)\n";
  s << "version = " << quoted(version()) << "\n";
  s << "command = " << quoted(io::commandLine()) << "\n";
  io::writeFileAtomic((out / "summary.toml").string(), s.str());

  RunOutcome outcome;
  outcome.status = status;
  outcome.point = point;
  outcome.first_mark = std::move(results.front().first_mark);
  outcome.last_mark = std::move(results.front().last_mark);
  if (options.summary_line)
    std::fprintf(stderr, "%s: %d replicas %s: %s; combined summary in %s\n", scene.name.c_str(),
                 replicas, std::string(analysis::nameOf(status)).c_str(),
                 point.regime ? std::string(analysis::nameOf(*point.regime)).c_str() : "-",
                 (out / "summary.toml").string().c_str());
  outcome.exit_code = status == RunStatus::Completed ? 0 : code != 0 ? code : 2;
  return outcome;
}

}  // namespace panflow::app
