// The run budget: before anything runs, a lower bound on the work a scene
// asks for (events, DEM steps, frames, grid sites). A scene inside the
// documented ranges but far outside what can finish (f = 1e9 Hz, g = 1e300,
// a 1e6 m pan, dt = 1e-300 s) is refused with the estimate instead of
// running for ever.
#pragma once

#include <string>

#include "panflow/io/scene.hpp"

namespace panflow::app {

inline constexpr double kMaxEvents = 1e11;        // about a day at 1-2 M events/s
inline constexpr double kMaxDemSteps = 1e9;       // time steps
inline constexpr double kMaxFrames = 1e8;         // frames handed to the outputs
inline constexpr double kMaxPanSizeSigma = 2000;  // R, A_c, lid height in sigma
inline constexpr long kMaxParticles = 2'000'000;  // the engine keeps about 1 kB per particle
inline constexpr double kMaxCells = 5e8;          // the engines' cell grid: 4 bytes each and more
// Lengths in metres: squares and products of these stay far inside double
// precision (1e-308 to 1e308) with the speeds and times they combine with.
inline constexpr double kMinLengthMetres = 1e-100;
inline constexpr double kMaxLengthMetres = 1e100;

// Throws InputError naming the key, its value and the estimate.
void checkRunBudget(const io::Scene& scene);

// The wall-time limit of a run, derived from the same estimate: the events
// estimated above are a lower bound (a dense bed needs up to a few hundred
// times more, at 0.1-1 M events/s on a loaded machine), so a run is allowed
// 10 ms of wall time per estimated event, between 10 minutes and a day. A
// run that exceeds it (or is on course to exceed it twice over) is outside
// anything the estimate foresaw and stops with that diagnosis.
inline constexpr double kWallSecondsPerEstimatedEvent = 1e-2;
inline constexpr double kWallSecondsPerParticleStep = 1e-5;  // DEM: a step is nearly fixed work
inline constexpr double kMinWallLimit = 600;
inline constexpr double kMaxWallLimit = 86400;

// A bed at rest (the settle before the drive, or a pan that never moves)
// costs far more than the estimate above: once it has settled its packing
// collapses inelastically and the TC model (physics.tc_time) keeps the
// collapsed clusters colliding every few tc_time. Measured on the default
// scene (docs/model-choices.md, "A resting bed"): about 7e4 collisions per
// particle per second of rest from 0.3 s on, 2 500 times the free-fall rate.
// The estimate counts a lower bound of it: kRestCollisionsPerTcTime per
// particle per tc_time of rest after the first kRestOnsetSeconds (while the
// bed still falls; the default 0.1 s settle adds nothing).
inline constexpr double kRestOnsetSeconds = 0.15;
inline constexpr double kRestCollisionsPerTcTime = 0.05;  // 2.5e4 per second at tc_time = 2e-6 s
// A run whose rest alone is estimated above this many events is warned about
// before it starts (a minute or more at 0.2-1 M events/s).
inline constexpr double kRestWarningEvents = 1e7;

struct RestEstimate {
  double seconds = 0;  // simulated time with the pan at rest [s]
  double events = 0;   // a lower bound on their events (0 with the TC model off)
  std::string what;    // "run.settle_time = 1 s", "drive.frequency = 0 (...)": why it rests
};
RestEstimate estimateRest(const io::Scene& scene);

// A warning for stderr before the run when the rest alone needs more than
// kRestWarningEvents; empty otherwise.
std::string restWarning(const io::Scene& scene);

struct RunEstimate {
  double work = 0;        // events (event-driven) or particle steps (DEM), a lower bound
  const char* unit = "";  // "events" or "particle steps"
  double wall_limit = 0;  // [s]
  std::string text;       // "the scene's estimate is at least ... which allows ... s"
};
RunEstimate estimateRun(const io::Scene& scene);

}  // namespace panflow::app
