// panflow command line.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "chart.hpp"
#include "export_cmd.hpp"
#include "figure_cmd.hpp"
#include "interrupt.hpp"
#include "movie.hpp"
#include "panflow/core/error.hpp"
#include "panflow/core/version.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/provenance.hpp"
#include "panflow/io/scene.hpp"
#include "render_snapshots.hpp"
#include "simulate.hpp"
#include "stability.hpp"
#include "sweep.hpp"

namespace {

// Durations, counts and other positive values: finite, > 0 and not subnormal (CLI11's
// PositiveNumber lets NaN through, and a subnormal time is a typo).
const CLI::Validator kPositiveTime(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      const double x = std::strtod(text.c_str(), &end);
      if (text.empty() || end == text.c_str() || *end != '\0')
        return "'" + text + "' is not a number";
      if (!std::isfinite(x) || !(x > 0) || !std::isnormal(x))
        return "'" + text + "' must be a finite number > 0 (and not below 2.2e-308)";
      return "";
    },
    "POSITIVE", "positive finite number");

struct SceneArgs {
  std::string scene;
  std::vector<std::string> sets;
  double duration = -1;
  bool validate = false;
  double wall_limit = 0;
};

void addSceneArgs(CLI::App* cmd, SceneArgs& a) {
  cmd->add_option("SCENE", a.scene,
                  "scene file (TOML, see docs/scenes.md); omitted: the built-in default scene "
                  "(scenes/default.toml)");
  cmd->add_option("--set", a.sets,
                  "override a scene value, e.g. --set drive.frequency=23.4 --set "
                  "'physics.pan_radius=\"33 sigma\"' (repeatable, applied in order)")
      ->type_name("SECTION.KEY=VALUE");
  cmd->add_option("--duration", a.duration, "driven time to simulate [s] (overrides run.duration)")
      ->check(kPositiveTime);
  cmd->add_flag("--validate", a.validate,
                "validation mode: check overlaps, containment and cells after every event");
  cmd->add_option("--wall-limit", a.wall_limit,
                  "stop the run with a diagnosis after this many wall seconds (default: derived "
                  "from the scene's estimate, 10 min to 1 day)")
      ->check(kPositiveTime);
}

panflow::io::Scene loadScene(const SceneArgs& a) {
  std::vector<std::string> sets = a.sets;
  if (a.duration > 0) sets.push_back("run.duration=" + panflow::app::overrideNumber(a.duration));
  if (a.validate) sets.push_back("engine.validate=true");
  return a.scene.empty() ? panflow::io::defaultScene(sets) : panflow::io::loadScene(a.scene, sets);
}

// The options every many-run job (sweep, chart, stability) takes.
void addJobArgs(CLI::App* cmd, std::vector<std::string>& sets, int& jobs, std::string& out_dir,
                bool& quiet, const std::string& out_help) {
  cmd->add_option("--set", sets, "override a scene value for every run (repeatable)")
      ->type_name("SECTION.KEY=VALUE");
  cmd->add_option("--jobs,-j", jobs, "worker processes (default: the number of cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", out_dir, out_help);
  cmd->add_flag("--quiet,-q", quiet, "no progress lines");
}

// --format png|svg|pdf for the commands that write figures.
void addFormatArg(CLI::App* cmd, std::vector<std::string>& formats) {
  cmd->add_option("--format", formats,
                  "figure formats: png, svg, pdf (repeatable or comma-separated; default png)")
      ->delimiter(',')
      ->type_name("png|svg|pdf");
}

std::string selfPath() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

}  // namespace

int main(int argc, char** argv) {
  // First of all, so that a signal during start-up is already handled.
  panflow::app::installStopHandlers();
  CLI::App app{
      "panflow: event-driven hard-sphere simulation of a granular bed in a vibrating, tilted "
      "cylindrical pan (Baran et al., PRE 2006), with measures of the tangential and radial "
      "circulation.\nPhysics: the model (docs/model.md, sections M1-M5) and docs/model-choices.md; "
      "scene format: docs/scenes.md."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("panflow ") + panflow::version());

  SceneArgs sim_args;
  std::string out_dir;
  bool quiet = false;
  CLI::App* simulate = app.add_subcommand(
      "simulate",
      "Simulate a scene and write under output/<scene>/ (or --out): scene.resolved.toml (every "
      "value used), snapshots.pfs (docs/snapshot-format.md), measures.csv (omega_t, omega_r, "
      "energies, heights, events by kind per snapshot), period_measures.csv (period-averaged "
      "omega_t, omega_r) and summary.toml (events, events/s, wall time per simulated second, "
      "failures). Exit status: 0 ok, 1 bad input, 2 physics failure, 130 interrupted.");
  addSceneArgs(simulate, sim_args);
  simulate->add_option("--out", out_dir, "output folder (default output/<scene name>)");
  simulate->add_flag("--quiet,-q", quiet, "no progress bar");

  SceneArgs run_args;
  std::string run_out;
  bool run_quiet = false, run_snapshots = false, run_serial = false;
  CLI::App* run = app.add_subcommand(
      "run",
      "Simulate a scene and render it in one pass (frames go from the engine to a render thread "
      "and on to an encoder thread, which keep pace with it): writes under output/<scene>/ (or --out) movie.mp4 (H.264, settings in "
      "[render]), poster.png (the last movie frame), measures.csv, period_measures.csv, "
      "summary.toml and scene.resolved.toml. Without SCENE: the built-in default scene.");
  addSceneArgs(run, run_args);
  run->add_option("--out", run_out, "output folder (default output/<scene name>)");
  run->add_flag("--snapshots", run_snapshots, "also write snapshots.pfs");
  run->add_flag("--quiet,-q", run_quiet, "no progress bar");
  run->add_flag("--serial", run_serial,
                "draw and encode each movie frame in turn with the engine, on one thread "
                "(slower; the same files)");

  panflow::app::RenderOptions render_options;
  bool render_quiet = false;
  CLI::App* render = app.add_subcommand(
      "render",
      "Re-render saved snapshots (a .pfs file written by simulate) with other camera, colour or "
      "time settings, without simulating: movie.mp4 and poster.png. The scene stored in the "
      "snapshot file is used unless --scene is given; --set changes it (e.g. --set "
      "render.camera.preset=top --set render.colour=height).");
  render->add_option("SNAPSHOTS", render_options.snapshots, "snapshot file (.pfs)")->required();
  render->add_option("--scene", render_options.scene,
                     "scene file to use instead of the embedded one");
  render->add_option("--set", render_options.sets, "override a scene value (repeatable)")
      ->type_name("SECTION.KEY=VALUE");
  render->add_option("--out", render_options.out_dir,
                     "output folder (default: the snapshot file's)");
  render->add_flag("--quiet,-q", render_quiet, "no progress bar");

  panflow::app::ExportOptions export_options;
  bool export_quiet = false;
  CLI::App* export_cmd = app.add_subcommand(
      "export",
      "Write saved snapshots (a .pfs file) in a format other tools open: extxyz (extended XYZ: "
      "OVITO, ASE), lammps (LAMMPS dump: read_dump, OVITO) or vtk (one VTK PolyData .vtp per "
      "frame for the particles and one for the pan, with a .pvd time series: ParaView). Files: "
      "<stem>.extxyz, <stem>.lammpstrj or <stem>.pvd + <stem>/ in the snapshot file's folder "
      "(or --out); layouts in docs/export.md.");
  export_cmd->add_option("SNAPSHOTS", export_options.snapshots, "snapshot file (.pfs)")->required();
  export_cmd->add_option("--format", export_options.format, "extxyz, lammps or vtk")->required();
  export_cmd
      ->add_option("--frames", export_options.frames,
                   "frames to export, START:STOP:STEP as in Python (STOP excluded, each part "
                   "optional, negative counts from the end), e.g. ::10 or 100:; default all")
      ->type_name("START:STOP:STEP");
  export_cmd->add_option("--out", export_options.out_dir,
                         "output folder (default: the snapshot file's)");
  export_cmd->add_flag("--quiet,-q", export_quiet, "no progress bar");

  panflow::app::FigureOptions figure_options;
  bool figure_quiet = false;
  CLI::App* figure = app.add_subcommand(
      "figure",
      "Draw one of the paper's field figures of a state point (docs/model.md M5) and write "
      "<kind>.png and the field as <kind>.csv (cell centres, values, sample counts) under "
      "output/<scene>/ (or --out). Simulates SCENE (default: built-in) unless --from gives a "
      "snapshot file. Kinds: velocity-bottom (mean velocity of the layer nearest the bottom, seen "
      "from above), velocity-section (in-plane velocity of a vertical slab one sigma thick through "
      "the centre, direction only), pressure (contact-zone pressure in the frame turning with "
      "omega t, with the azimuth of its maximum), slice (the slab's particles with its velocity).");
  figure->add_option("SCENE", figure_options.scene,
                     "scene file (default: the built-in default scene)");
  figure
      ->add_option("--kind", figure_options.kind,
                   "velocity-bottom | velocity-section | pressure | slice")
      ->required()
      ->check(CLI::IsMember(panflow::app::figureKinds()));
  figure->add_option("--from", figure_options.from,
                     "average saved snapshots (.pfs) instead of simulating");
  figure
      ->add_option("--snapshots", figure_options.snapshots,
                   "frames averaged for velocity fields (default 400 = the paper's 0.4 s at 1 ms)")
      ->check(kPositiveTime);
  figure->add_option("--azimuth", figure_options.azimuth_deg,
                     "section azimuth in degrees (lab frame)");
  figure->add_flag("--follow-normal", figure_options.follow_normal,
                   "section turns with the azimuth of the pan normal");
  figure->add_option("--set", figure_options.sets, "override a scene value (repeatable)")
      ->type_name("SECTION.KEY=VALUE");
  figure->add_option("--duration", figure_options.duration, "driven time to simulate [s]")
      ->check(kPositiveTime);
  figure
      ->add_option("--revolutions", figure_options.revolutions,
                   "pressure: pan revolutions averaged after the 2 s transient (the paper: 300; "
                   "sets run.duration); default: all the run gives")
      ->check(kPositiveTime);
  figure->add_option("--out", figure_options.out_dir, "output folder");
  addFormatArg(figure, figure_options.formats);
  figure->add_flag("--quiet,-q", figure_quiet, "no progress bar");

  panflow::app::SweepOptions sweep_options;
  bool sweep_quiet = false, sweep_no_thumbnails = false;
  double sweep_duration = -1;
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run a grid of state points over the forcing plane (f, alpha) and write under "
      "output/<scene>/sweep/ (or --out): points/<f..._a...>.toml per point (measures with block "
      "standard errors, regime, reason; written atomically), points/<...>/ (summary, resolved "
      "scene, "
      "thumbnail), sweep.csv (all points), timings.csv, circulation.png (omega_t, omega_r against "
      "alpha per f), phase_diagram.png (regimes over (f, alpha)) and atlas.png (the thumbnails at "
      "their (f, alpha)). A sweep started again skips the points already done. Under mpirun (when "
      "built with MPI) the ranks share the points. See docs/sweep.md.");
  sweep->add_option("SCENE", sweep_options.scene,
                    "scene file (default: the built-in default scene)");
  sweep
      ->add_option("--f", sweep_options.f_axis,
                   "frequencies [Hz]: start:stop:count (both ends included) or a list a,b,c")
      ->capture_default_str();
  sweep
      ->add_option("--alpha", sweep_options.alpha_axis,
                   "phase shifts [deg]: start:stop:count (a whole turn leaves out the end, which "
                   "is the start again) or a list")
      ->capture_default_str();
  sweep
      ->add_option("--duration", sweep_duration,
                   "driven time per point [s] (overrides run.duration)")
      ->check(kPositiveTime);
  sweep->add_flag("--retry-failed", sweep_options.retry_failed,
                  "run again the points recorded as failed");
  sweep->add_flag("--no-thumbnails", sweep_no_thumbnails, "no thumbnails (and no atlas)");
  addFormatArg(sweep, sweep_options.formats);
  addJobArgs(sweep, sweep_options.sets, sweep_options.jobs, sweep_options.out_dir, sweep_quiet,
             "sweep folder (default output/<scene>/sweep)");

  panflow::app::ChartOptions chart_options;
  bool chart_quiet = false;
  CLI::App* chart = app.add_subcommand(
      "chart",
      "Speed against accuracy: run each method and level of modelling (event-driven exact, looser "
      "root tolerance, vertical wall, small-angle bottom, smooth spheres, smaller pan, shorter "
      "run; "
      "soft-sphere DEM at several steps and stiffnesses) at representative state points (heap, "
      "toroidal inward and outward, gas; or one per SCENE) and compare each with a longer exact "
      "reference: chart.png, chart.csv and chart.md (the table of docs/accuracy.md) under "
      "output/chart/ (or --out). Runs are kept: a chart started again reuses them.");
  chart->add_option("SCENE", chart_options.scenes,
                    "scenes, one state point each (default: the built-in points)");
  chart
      ->add_option("--duration", chart_options.duration,
                   "driven time per run [s] (default: the scene's)")
      ->check(kPositiveTime);
  chart
      ->add_option("--reference-factor", chart_options.reference_factor,
                   "the reference runs this many times longer (default 3)")
      ->check(CLI::Range(1.0, 100.0));
  chart->add_flag("--quick", chart_options.quick,
                  "tiny configuration (300 particles, 2 points, 6 settings)");
  addFormatArg(chart, chart_options.formats);
  addJobArgs(chart, chart_options.sets, chart_options.jobs, chart_options.out_dir, chart_quiet,
             "output folder (default output/chart, or output/<scene>/chart for one SCENE)");

  panflow::app::StabilityOptions stability_options;
  bool stability_quiet = false;
  CLI::App* stability = app.add_subcommand(
      "stability",
      "Where methods fail: run each method setting known to break (event-driven without the TC "
      "model, constant restitution, low bottom restitution, a loose root tolerance; DEM with too "
      "large a step or too soft a spring) next to the working defaults over a set of frequencies, "
      "and map which runs stay valid, which get slow (event rates exploding) and which stop with "
      "a diagnosis: stability.png and stability.csv (with each diagnosis) under "
      "output/<scene>/stability/ (or --out). See docs/stability.md.");
  stability->add_option("SCENE", stability_options.scene,
                        "scene file (default: the built-in default)");
  stability
      ->add_option("--f", stability_options.f_axis, "frequencies [Hz]: list or start:stop:count")
      ->capture_default_str();
  stability->add_option("--duration", stability_options.duration, "driven time per run [s]")
      ->capture_default_str()
      ->check(kPositiveTime);
  stability
      ->add_option("--slow-events", stability_options.slow_events,
                   "events per particle per simulated second above which a run is 'slow'")
      ->capture_default_str()
      ->check(kPositiveTime);
  stability->add_flag("--quick", stability_options.quick, "tiny bed (300 particles, R = 6 sigma)");
  stability->add_flag(
      "--validate", stability_options.validate,
      "validation mode in every run (overlaps and containment after every event; slow)");
  addFormatArg(stability, stability_options.formats);
  addJobArgs(stability, stability_options.sets, stability_options.jobs, stability_options.out_dir,
             stability_quiet, "output folder (default output/<scene>/stability)");

  panflow::app::SweepPointOptions point_options;
  bool point_no_thumbnail = false;
  CLI::App* sweep_point = app.add_subcommand(
      "sweep-point", "One state point of a sweep (what `sweep` runs in each worker process).");
  sweep_point->group("");  // internal: not listed in --help
  sweep_point->add_option("SCENE", point_options.scene, "scene file");
  sweep_point->add_option("--set", point_options.sets, "override a scene value (repeatable)");
  sweep_point->add_option("--out", point_options.out_dir, "the point's folder")->required();
  sweep_point->add_flag("--no-thumbnail", point_no_thumbnail, "no thumbnail");

  // Command-line errors are bad input: exit 1 as documented (CLI11 would
  // use its own codes, 105-109); --help and --version exit 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  panflow::io::setCommandLine(argc, argv);

  try {
    if (*simulate) {
      const panflow::io::Scene scene = loadScene(sim_args);
      panflow::app::SimulateOptions options;
      options.out_dir = out_dir;
      options.progress = !quiet;
      options.wall_limit = sim_args.wall_limit;
      return panflow::app::simulate(scene, options);
    }
    if (*run) {
      if (!run_snapshots) run_args.sets.insert(run_args.sets.begin(), "output.snapshots=false");
      const panflow::io::Scene scene = loadScene(run_args);
      panflow::app::SimulateOptions options;
      options.out_dir = run_out;
      options.progress = !run_quiet;
      options.wall_limit = run_args.wall_limit;
      const auto threading = run_serial ? panflow::app::MovieThreading::Serial
                                        : panflow::app::MovieThreading::Pipelined;
      options.extra_sink = [&scene, threading](const panflow::sim::SimConfig& config,
                                               const std::string& out, double t0, double t_end) {
        return panflow::app::makeMovieSink(scene, config, out, t0, t_end, threading);
      };
      return panflow::app::simulate(scene, options);
    }
    if (*figure) {
      figure_options.progress = !figure_quiet;
      return panflow::app::makeFigure(figure_options);
    }
    if (*sweep) {
      sweep_options.progress = !sweep_quiet;
      sweep_options.thumbnails = !sweep_no_thumbnails;
      if (sweep_duration > 0)
        sweep_options.sets.push_back("run.duration=" +
                                     panflow::app::overrideNumber(sweep_duration));
      sweep_options.self = selfPath();
      return panflow::app::sweep(sweep_options);
    }
    if (*chart) {
      chart_options.progress = !chart_quiet;
      chart_options.self = selfPath();
      return panflow::app::chart(chart_options);
    }
    if (*stability) {
      stability_options.progress = !stability_quiet;
      stability_options.self = selfPath();
      return panflow::app::stability(stability_options);
    }
    if (*sweep_point) {
      point_options.thumbnail = !point_no_thumbnail;
      return panflow::app::sweepPoint(point_options);
    }
    if (*export_cmd) {
      export_options.progress = !export_quiet;
      export_options.command_line = panflow::io::provenanceLine();
      return panflow::app::exportSnapshots(export_options);
    }
    if (*render) {
      render_options.progress = !render_quiet;
      return panflow::app::renderSnapshots(render_options);
    }
  } catch (const panflow::InputError& e) {
    std::fprintf(stderr, "panflow: error: %s\n", e.what());
    return 1;
  } catch (const panflow::Error& e) {
    std::fprintf(stderr, "panflow: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "panflow: error: out of memory: a setting asks for more memory than there is "
                 "(check the sizes: physics.particles, physics.pan_radius, physics.lid_height, "
                 "physics.orbit_radius, engine.cell_factor, render.width and render.height)\n");
    return 1;
  } catch (const std::length_error& e) {
    std::fprintf(stderr,
                 "panflow: error: a setting asks for an impossibly large array (%s); check the "
                 "sizes: physics.particles, physics.pan_radius, physics.lid_height, "
                 "physics.orbit_radius, engine.cell_factor\n",
                 e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "panflow: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
