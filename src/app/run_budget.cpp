#include "run_budget.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "panflow/core/error.hpp"

namespace panflow::app {

namespace {

std::string g(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

}  // namespace

void checkRunBudget(const io::Scene& scene) {
  const sim::SimConfig& c = scene.sim;
  const double sigma = c.material.sigma;
  const double simulated =
      (scene.run.initial == "random" ? scene.run.settle_time : 0) + scene.run.duration;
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

  const double frames = simulated / scene.run.snapshot_interval;
  if (frames > kMaxFrames)
    throw InputError(where + "run.snapshot_interval = " + g(scene.run.snapshot_interval) +
                     " s asks for " + g(frames) + " frames over " + g(simulated) + " s (at most " +
                     g(kMaxFrames) + ")");

  if (scene.method == "dem") {
    double dt = scene.dem.time_step;
    if (!(dt > 0)) return;  // derived from the stiffness, which the DEM checks itself
    const double steps = simulated / dt;
    if (steps > kMaxDemSteps)
      throw InputError(where + "dem.time_step = " + g(dt) + " s needs " + g(steps) + " steps for " +
                       g(simulated) + " s simulated (the run budget is " + g(kMaxDemSteps) +
                       " steps); use dem.time_step = 0 (derived from the contact time)");
    return;
  }
  // Every particle takes part in at least one event per pan period (the
  // bottom rises under it) and per free-fall time over sigma (it lands).
  const double fall_rate = std::sqrt(c.material.gravity / sigma);
  const double rate = std::max(c.pan.frequency, fall_rate);
  const double events = static_cast<double>(c.particles) * simulated * rate;
  if (events > kMaxEvents) {
    const std::string cause = c.pan.frequency >= fall_rate
                                  ? "drive.frequency = " + g(c.pan.frequency) + " Hz"
                                  : "physics.gravity = " + g(c.material.gravity) +
                                        " m/s^2 (sqrt(g/sigma) = " + g(fall_rate) + " landings/s)";
    throw InputError(where + cause + " needs at least ~" + g(events) + " events (" +
                     std::to_string(c.particles) + " particles x " + g(simulated) + " s x " +
                     g(rate) + " events/s each); the run budget is " + g(kMaxEvents) +
                     " events (about a day); lower that value, physics.particles or run.duration");
  }
}

}  // namespace panflow::app
