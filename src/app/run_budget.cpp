#include "run_budget.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "panflow/core/error.hpp"
#include "panflow/dem/contact.hpp"
#include "panflow/sim/engine.hpp"

namespace panflow::app {

namespace {

std::string g(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

}  // namespace

RestEstimate estimateRest(const io::Scene& scene) {
  const sim::SimConfig& c = scene.sim;
  RestEstimate rest;
  const double settle = scene.run.randomInitial() ? scene.run.settle_time : 0;
  // A pan with no frequency, or with neither orbit nor tilt, never moves (M1).
  const bool static_pan = c.pan.frequency == 0 || (c.pan.orbit_radius == 0 && c.pan.tilt == 0);
  rest.seconds = settle + (static_pan ? scene.run.duration : 0);
  if (static_pan)
    rest.what = (c.pan.frequency == 0 ? std::string("drive.frequency = 0")
                                      : std::string("physics.orbit_radius = 0 and tilt 0")) +
                ": the pan never moves";
  else
    rest.what = "run.settle_time = " + g(settle) + " s";
  // Without the TC model the collapse is not held off: the event-storm
  // detector stops such a run instead (docs/stability.md).
  const double tc = c.material.tc_time;
  if (scene.method != io::Method::Dem && tc > 0)
    rest.events = static_cast<double>(c.particles) *
                  std::max(0.0, rest.seconds - kRestOnsetSeconds) * kRestCollisionsPerTcTime / tc;
  return rest;
}

std::string restWarning(const io::Scene& scene) {
  const RestEstimate rest = estimateRest(scene);
  if (!(rest.events > kRestWarningEvents)) return {};
  return scene.source + ": warning: the pan rests for " + g(rest.seconds) + " s (" + rest.what +
         "), and a bed at rest costs far more than a driven one: once settled its packing "
         "collapses and the TC model (physics.tc_time) keeps it colliding, about 7e4 collisions "
         "per particle per simulated second; this rest alone needs at least " +
         g(rest.events) + " events (about " + g(rest.events / 1e6) +
         " s of wall time at 1 M events/s). Settle a bed once and start other runs from its "
         "snapshot (run.initial), or shorten the rest; see docs/scenes.md (run.settle_time)";
}

void checkRunBudget(const io::Scene& scene) {
  const sim::SimConfig& c = scene.sim;
  const double sigma = c.material.sigma;
  const double simulated =
      (scene.run.randomInitial() ? scene.run.settle_time : 0) + scene.run.duration;
  const std::string where = scene.source + ": ";

  if (c.particles > kMaxParticles)
    throw InputError(where + "physics.particles = " + std::to_string(c.particles) +
                     " is more than " + std::to_string(kMaxParticles) +
                     " (the run budget: about 1 kB of memory each, and " +
                     "the events grow with the count)");
  struct Size {
    const char* key;
    double value;
  };
  for (const Size& s :
       {Size{"physics.pan_radius", c.pan.radius}, Size{"physics.orbit_radius", c.pan.orbit_radius},
        Size{"physics.lid_height", c.pan.has_lid ? c.pan.lid_height : 0}})
    if (s.value / sigma > kMaxPanSizeSigma)
      throw InputError(
          where + s.key + " = " + g(s.value) + " m is " + g(s.value / sigma) +
          " sigma; the cell grid and the bed placement scale with its square (at most " +
          g(kMaxPanSizeSigma) + " sigma)");

  // Both engines keep a lab-frame cell grid over the pan's reach (an int
  // count of cells, several arrays of that length).
  const sim::CellGrid grid = sim::CellGrid::forPan(c.pan, c.material, c.engine.cell_factor);
  const double cells = double(grid.dims[0]) * double(grid.dims[1]) * double(grid.dims[2]);
  if (cells > kMaxCells)
    throw InputError(where + "physics.pan_radius = " + g(c.pan.radius / sigma) + " sigma, " +
                     (c.pan.has_lid
                          ? "physics.lid_height = " + g(c.pan.lid_height / sigma) + " sigma"
                          : std::string("no lid")) +
                     " and engine.cell_factor = " + g(c.engine.cell_factor) +
                     " make a cell grid of " + g(cells) + " cells (at most " + g(kMaxCells) +
                     "); raise engine.cell_factor (cells of that many sigma) or shrink the pan");

  // Double precision: the engine squares distances and times, so every length
  // must stay far inside its range. The pan sizes are bounded in sigma above,
  // so the range for sigma follows from the largest of them.
  const double largest =
      std::max({c.pan.radius, c.pan.orbit_radius, c.pan.has_lid ? c.pan.lid_height : 0.0, sigma});
  if (sigma < kMinLengthMetres || largest > kMaxLengthMetres) {
    const double sigma_max = kMaxLengthMetres / (largest / sigma);
    throw InputError(where + "physics.sigma = " + g(sigma) + " m is outside what double " +
                     "precision holds for this scene: its lengths must lie between " +
                     g(kMinLengthMetres) + " m and " + g(kMaxLengthMetres) +
                     " m (squared distances overflow or vanish beyond), and the pan's largest " +
                     "length is " + g(largest / sigma) + " sigma; valid here: " +
                     g(kMinLengthMetres) + " m <= physics.sigma <= " + g(sigma_max) + " m");
  }
  if (scene.method != io::Method::Dem) {
    // A contact refined no closer than the shell half-width can be found
    // after the particles have passed beyond what the neighbour lists cover.
    const double shell_half_width = 0.5 * (c.engine.neighbour_shell - 1);
    if (c.engine.root_tolerance >= shell_half_width)
      throw InputError(where + "engine.root_tolerance = " + g(c.engine.root_tolerance) +
                       " (fraction of sigma) is not below the neighbour shell's half-width " +
                       "(engine.neighbour_shell - 1) / 2 = " + g(shell_half_width) +
                       ": contacts would be found after the particles moved beyond their " +
                       "neighbour lists; valid here: 0 < engine.root_tolerance < " +
                       g(shell_half_width) + " (default 1e-12; 0.05 is already loose, see " +
                       "docs/stability.md)");
  }

  const double frames = simulated / scene.run.snapshot_interval;
  if (frames > kMaxFrames) {
    const std::string span = scene.run.randomInitial()
                                 ? "run.settle_time + run.duration = " + g(scene.run.settle_time) +
                                       " s + " + g(scene.run.duration) + " s"
                                 : "run.duration = " + g(simulated) + " s";
    throw InputError(where + "run.snapshot_interval = " + g(scene.run.snapshot_interval) +
                     " s over " + span + " asks for " + g(frames) + " frames (at most " +
                     g(kMaxFrames) + "); raise run.snapshot_interval or shorten the run");
  }

  if (scene.method == io::Method::Dem) {
    double dt = scene.dem.time_step;
    if (!(dt > 0)) return;  // derived from the stiffness, which the DEM checks itself
    const double steps = simulated / dt;
    if (steps > kMaxDemSteps)
      throw InputError(where + "dem.time_step = " + g(dt) + " s needs " + g(steps) + " steps for " +
                       g(simulated) + " s simulated (the run budget is " + g(kMaxDemSteps) +
                       " steps); use dem.time_step = 0 (derived from the contact time)");
    return;
  }
  // A lower bound on collisions, not on the engine's events: in a driven bed
  // every particle collides about once per pan period or more (the bottom
  // lifts the bed) and once per free-fall time over sigma (it lands). The
  // engine's bookkeeping events (neighbour-list rebuilds, rechecks) and the
  // extra collisions of dense beds come on top.
  const double fall_rate = std::sqrt(c.material.gravity / sigma);
  const double rate = std::max(c.pan.frequency, fall_rate);
  const double driven_events = static_cast<double>(c.particles) * simulated * rate;
  const RestEstimate rest = estimateRest(scene);
  if (driven_events + rest.events > kMaxEvents && rest.events > driven_events)
    throw InputError(where + "the pan rests for " + g(rest.seconds) + " s (" + rest.what +
                     ") and a bed at rest collides about 7e4 times per particle per second: at "
                     "least ~" +
                     g(rest.events) + " events; the run budget is " + g(kMaxEvents) +
                     " events (about a day); shorten the rest or start from a settled snapshot "
                     "(run.initial)");
  if (driven_events + rest.events > kMaxEvents) {
    const std::string cause = c.pan.frequency >= fall_rate
                                  ? "drive.frequency = " + g(c.pan.frequency) + " Hz"
                                  : "physics.gravity = " + g(c.material.gravity) +
                                        " m/s^2 with physics.sigma = " + g(sigma) +
                                        " m (sqrt(g/sigma) = " + g(fall_rate) + " landings/s)";
    throw InputError(where + cause + " needs at least ~" + g(driven_events) + " events (" +
                     std::to_string(c.particles) + " particles x " + g(simulated) + " s x " +
                     g(rate) + " events/s each); the run budget is " + g(kMaxEvents) +
                     " events (about a day); lower that value, physics.particles or run.duration");
  }
}

RunEstimate estimateRun(const io::Scene& scene) {
  const sim::SimConfig& c = scene.sim;
  const double simulated =
      (scene.run.randomInitial() ? scene.run.settle_time : 0) + scene.run.duration;
  RunEstimate e;
  const RestEstimate rest = estimateRest(scene);
  double seconds_allowed = 0;
  if (scene.method == io::Method::Dem) {
    double dt = scene.dem.time_step;
    if (!(dt > 0)) {
      try {
        dt = dem::deriveContactLaws(c.material, c.approximations, scene.dem).time_step;
      } catch (const Error&) {
        dt = 0;  // the DEM refuses these laws itself, with its own message
      }
    }
    e.work = dt > 0 ? static_cast<double>(c.particles) * simulated / dt : 0;
    e.unit = "particle steps";
    seconds_allowed = e.work * kWallSecondsPerParticleStep;
  } else {
    const double rate = std::max(c.pan.frequency, std::sqrt(c.material.gravity / c.material.sigma));
    e.work = static_cast<double>(c.particles) * simulated * rate + rest.events;
    e.unit = "events";
    seconds_allowed = e.work * kWallSecondsPerEstimatedEvent;
  }
  e.wall_limit = std::clamp(seconds_allowed, kMinWallLimit, kMaxWallLimit);
  e.text = "the scene's estimate is at least " + g(e.work) + " " + e.unit + " (" +
           std::to_string(c.particles) + " particles, " + g(simulated) + " s simulated" +
           (rest.events > 0 ? ", " + g(rest.seconds) + " s of it with the pan at rest" : "") +
           "), which allows " + g(e.wall_limit) + " s of wall time";
  return e;
}

}  // namespace panflow::app
