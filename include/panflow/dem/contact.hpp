// Soft-sphere contact laws of the time-stepped DEM (model.md M2 recast as
// forces) and the parameters they are derived from. The event-driven engine
// applies M2 as instantaneous impulses; here every contact is a spring and a
// dashpot whose damping is set so that a binary collision gives M2's
// restitution.
#pragma once

#include <string>

#include "panflow/sim/params.hpp"

namespace panflow::dem {

enum class NormalModel { Linear, Hertz };

struct DemParams {
  // Normal force: "linear" (F = k_n d + c d') or "hertz" (F = k_h d^3/2 +
  // c d^1/4 d', Tsuji's damping, which keeps e independent of the speed).
  std::string model = "linear";
  // k_n [N/m]. The default keeps the deepest overlap at the typical impact
  // speed of the default scene (reference_speed) below 1% of sigma for the
  // stiffest case, a particle on a wall (m_eff = m): v sqrt(m/k_n) = 0.92%
  // sigma; a pair (m_eff = m/2) reaches 0.65%. Hertz: k_h is set so that a
  // pair at reference_speed reaches the same overlap as with the linear k_n.
  double stiffness = 2.0e4;
  double reference_speed = 0.5;  // typical impact speed [m/s] (Hertz k_h, t_c)
  // Fixed time step dt [s]; 0: shortest contact time / steps_per_contact. The
  // shortest contact is an undamped pair: t_c = pi sqrt(m/2 / k_n) = 0.47 ms
  // for the defaults, so dt = 18.9 us (25 steps per contact keeps the
  // velocity-Verlet energy error of a contact at the 0.1% level).
  double time_step = 0;
  double steps_per_contact = 25;
  // Cundall-Strack tangential spring k_t = tangential_ratio k_n: 2/7 gives a
  // sticking contact the tangential frequency of the normal one (the
  // tangential effective mass of spheres is 2/7 of the normal one).
  double tangential_ratio = 2.0 / 7.0;
  // Tangential dashpot set from beta0 (M2.1: a sticking contact returns
  // beta0 of its tangential velocity); false: an undamped tangential spring.
  bool tangential_damping = true;
  double skin = 0.1;          // Verlet-list skin, fraction of sigma
  double max_overlap = 0.05;  // failure limit, fraction of sigma
  // Failure limit on any particle's speed: speed_limit_factor times the
  // pan's maximum wall speed, plus free fall from the lid (see engine.hpp).
  double speed_limit_factor = 10;
  // Bottom contacts are handed out as BottomHit records, one per contact and
  // interval of at most this length [s]; 0: 1% of the pan period (1 ms for a
  // static pan).
  double hit_interval = 0;
};

// One normal law: linear F = k d + c d'; Hertz F = k d^3/2 + c d^1/4 d'.
struct NormalLaw {
  double stiffness = 0;     // k [N/m] or k_h [N/m^3/2]
  double damping = 0;       // c [kg/s] or [kg/(s m^1/4)]
  double mass = 0;          // effective mass m_eff [kg]
  double restitution = 1;   // the e it was calibrated for
  double contact_time = 0;  // duration of a binary collision (Hertz: at reference_speed) [s]
};

// Everything the engine needs, derived once from the material and DemParams.
struct ContactLaws {
  NormalModel model = NormalModel::Linear;
  NormalLaw pair;                      // particle-particle, m_eff = m/2, epsilon (M2.1)
  NormalLaw bottom;                    // particle-bottom, m_eff = m, epsilon_b (M2.3)
  NormalLaw wall;                      // side wall and lid, m_eff = m, wall_restitution (M2.2)
  double tangential_stiffness = 0;     // k_t [N/m]
  double pair_tangential_damping = 0;  // [kg/s], tangential m_eff = m/7
  double wall_tangential_damping = 0;  // [kg/s], tangential m_eff = 2m/7
  // Bottom traction [kg/s] on the centre's tangential velocity relative to
  // the bottom: -m ln(epsilon_b) / t_c(bottom), so that one impact scales it
  // by epsilon_b as M2.3 does (spin untouched, as in M2.3).
  double bottom_traction = 0;
  double shortest_contact_time = 0;  // undamped pair at reference_speed [s]
  double time_step = 0;              // dt [s]
};

// Throws panflow::InputError for an unknown model, out-of-range values, or an
// approximation of the pan's geometry (the DEM models the exact pan only).
ContactLaws deriveContactLaws(const sim::MaterialParams& material,
                              const sim::ModelApproximations& approximations,
                              const DemParams& params);

// Damping ratio zeta of a linear spring-dashpot with restitution e:
// e = exp(-pi zeta / sqrt(1 - zeta^2)).
double linearDampingRatio(double restitution);

// Dimensionless Hertz collision x'' = -x^3/2 - alpha x^1/4 x', x(0) = 0,
// x'(0) = 1: the restitution -x'(T) and the duration T at which x returns to 0.
struct HertzCollision {
  double restitution, duration;
};
HertzCollision hertzCollision(double alpha);
// The alpha that gives restitution e (bisection on hertzCollision).
double hertzDampingFor(double restitution);

}  // namespace panflow::dem
