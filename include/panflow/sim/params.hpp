// Plain definition structs for the engine (model.md M1, M2, M4). They are
// filled by the scene parser (module io) and read by the engine; the engine
// never parses anything itself. All quantities are SI (m, kg, s, rad).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "panflow/core/types.hpp"

namespace panflow::sim {

// Particles and collision rules (M2, M4).
struct MaterialParams {
  double sigma = 0.0115;            // particle diameter [m]
  double mass = 0.9e-3;             // particle mass [kg]
  double gravity = 9.81;            // [m/s^2], along -z
  double restitution = 0.6;         // epsilon, particle-particle (M2.1)
  double bottom_restitution = 0.8;  // epsilon_b, rough bottom (M2.3)
  double wall_restitution = 1.0;    // side wall and lid, normal direction (M2.2)
  double friction = 0.5;            // mu
  double beta0 = 0.35;              // rolling tangential restitution
  // If false, e(v) is the constant epsilon (no velocity dependence). Only for
  // stability studies: it brings back inelastic collapse (model.md M2).
  bool velocity_dependent_restitution = true;
  // TC model (Luding & McNamara 1998): a collision of a particle that already
  // collided less than tc_time ago is elastic and smooth. Without it a
  // particle resting on the moving bottom or on a neighbour undergoes a Zeno
  // cascade of ever shorter bounces (inelastic collapse, round-off at the
  // bottom). 0 switches it off (pure model.md M2). The default makes the
  // fewest collisions elastic on the default scene (docs/model-choices.md).
  double tc_time = 2e-6;
  // TC lift speed (resting contact, docs/model-choices.md): a collision with
  // the bottom, side wall or lid that the TC model makes elastic sends the
  // particle off at least this fast along the normal, relative to that
  // boundary (on the walls it matters only when wall_restitution < 1). Elastic bounces
  // keep their normal speed, so a particle resting on the bottom keeps
  // whatever speed it had when its bounces became shorter than tc_time; far
  // below g tc_time / 2 its hops come every few tens of ns (the root
  // tolerance's resolution): an event storm. 0 switches it off.
  double tc_lift_speed = 1e-5;

  // Named approximation of the exact model (model.md M1, last paragraph; the
  // pan's are in ModelApproximations).
  // false: smooth spheres. No tangential impulse in the pair rule (M2.1) nor
  // in the side-wall/lid rule (M2.2), only normal restitution; spins stay zero
  // (the engine zeroes initial spins). The rough bottom M2.3 is unchanged.
  bool spin = true;
};

// Pan geometry and drive (M1).
struct PanParams {
  double radius = 12.5 * 0.0115;       // R [m]
  double orbit_radius = 0.5 * 0.0115;  // A_c [m]
  double tilt = 1.5 * kPi / 180.0;     // gamma [rad]
  bool has_lid = true;
  double lid_height = 20 * 0.0115;           // H_lid above the bottom [m]
  double frequency = 25.5;                   // f [Hz]
  double phase_shift = 144.0 * kPi / 180.0;  // alpha [rad]
  // Time at which the drive starts; before it the pan rests in its pose at
  // drive time 0 (so the pose is continuous when the drive switches on).
  double drive_start = 0.0;
};

// Named approximations of the pan's geometry (model.md M1, last paragraph:
// "they must be named ... and never silently used"). The defaults are the
// exact model; the scene writes them out in every resolved scene (as
// physics.vertical_wall and physics.small_angle_bottom). The event-driven
// engine implements them; the DEM refuses them.
struct ModelApproximations {
  // Side wall = the vertical cylinder of radius R about the vertical line
  // through C(t), instead of about the tilted axis n(t) (M1). It translates
  // with C: its normal velocity is C'.n_w, while its tangential velocity at the
  // contact stays that of the pan's material V(x, t) (M2.2), so the gap and the
  // collision rule agree on whether a particle approaches.
  bool vertical_wall = false;
  // Bottom (and the lid, parallel to it) with the first-order normal
  // n_a = (gamma cos phi, gamma sin phi, 1) (sin gamma ~ gamma, cos gamma ~ 1):
  // the gap is the vertical height of the centre above the bottom, n_a.(r - C)
  // - sigma/2 with n_a unnormalised; the collision rule M2.3 uses n_a / |n_a|.
  // The orbit of C stays exact.
  bool small_angle_bottom = false;
};

// Engine controls: validation, failure detection and root finding.
struct EngineOptions {
  bool validate = false;            // full invariant checks after every event
  double overlap_tolerance = 1e-6;  // allowed overlap, fraction of sigma
  // Event-storm detection (cheap, always on): a particle taking part in more
  // than storm_events collisions within storm_window seconds of the window's
  // first stops the run (the window's length is kept to 1/2048 of it).
  double storm_window = 1e-3;
  long storm_events = 20000;  // 1 to kMaxStormEvents
  // The engine counts a particle's collisions in a window in 17 bits (and
  // stops the run at storm_events + 1), so larger values cannot be kept.
  static constexpr long kMaxStormEvents = (long(1) << 17) - 2;
  // Root search horizon for moving boundaries, fraction of the pan period; a
  // "recheck" event is scheduled at the horizon when no contact is found.
  double horizon_fraction = 0.125;
  // Root refinement tolerance on the gap, fraction of sigma.
  double root_tolerance = 1e-12;
  // Neighbour lists: two particles are neighbours while their shell centres
  // are closer than neighbour_shell * sigma; each particle may move
  // (neighbour_shell - 1) sigma / 2 from its centre before its list is rebuilt.
  double neighbour_shell = 1.5;
  // Neighbours stored per particle; a particle with more searches the grid
  // cells around it instead (slower, same result). 18 slots give the same
  // trajectories and costs as 24 in the benchmarks and the state points
  // (docs/benchmarks.md) in 12 bytes a particle less.
  long neighbour_capacity = 18;
  // Grid cell edge as a multiple of sigma (at least neighbour_shell).
  double cell_factor = 1.0;
  // Use the slow reference event queue (std::set) instead of the heap; for
  // testing the fast queue against it.
  bool reference_queue = false;
  // Predict pairs against every particle instead of the cell grid's
  // neighbours; O(N^2), for testing the grid.
  bool all_pairs = false;
  // Hand out the bottom collisions with each frame (model.md M5 pressure).
  bool record_bottom_hits = false;
};

// Initial state. If positions is empty the engine's caller is expected to use
// makeRandomBed() (see initial.hpp).
struct ParticleState {
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> spin;
};

struct SimConfig {
  MaterialParams material;
  PanParams pan;
  ModelApproximations approximations;
  EngineOptions engine;
  long particles = 2175;
};

}  // namespace panflow::sim
