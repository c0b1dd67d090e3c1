#include "panflow/dem/contact.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "panflow/core/error.hpp"
#include "panflow/core/types.hpp"

namespace panflow::dem {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("dem: " + what);
}

NormalLaw linearLaw(double k, double mass, double e) {
  const double zeta = linearDampingRatio(e);
  const double omega0 = std::sqrt(k / mass);
  NormalLaw law;
  law.stiffness = k;
  law.damping = 2 * zeta * std::sqrt(mass * k);
  law.mass = mass;
  law.restitution = e;
  law.contact_time = kPi / (omega0 * std::sqrt(1 - zeta * zeta));
  return law;
}

NormalLaw hertzLaw(double k_h, double mass, double e, double speed) {
  // Scales of the dimensionless collision: overlap (m v^2 / k_h)^(2/5), time overlap / v.
  const double overlap_scale = std::pow(mass * speed * speed / k_h, 0.4);
  const double alpha = hertzDampingFor(e);
  NormalLaw law;
  law.stiffness = k_h;
  law.damping = alpha * std::sqrt(mass * k_h);
  law.mass = mass;
  law.restitution = e;
  law.contact_time = hertzCollision(alpha).duration * overlap_scale / speed;
  return law;
}

}  // namespace

double linearDampingRatio(double restitution) {
  if (restitution >= 1) return 0;
  const double l = std::log(restitution);
  return -l / std::sqrt(kPi * kPi + l * l);
}

HertzCollision hertzCollision(double alpha) {
  // RK4 on (x, x'); the crossing x = 0 is interpolated linearly.
  auto accel = [alpha](double x, double v) {
    const double xp = std::max(x, 0.0);
    return -xp * std::sqrt(xp) - alpha * std::sqrt(std::sqrt(xp)) * v;
  };
  const double h = 2e-4;
  double x = 0, v = 1, t = 0;
  while (t < 100) {
    const double k1x = v, k1v = accel(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
    const double x1 = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double v1 = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (x1 <= 0 && t > 0) {
      const double s = x / (x - x1);
      return {-(v + s * (v1 - v)), t + s * h};
    }
    x = x1, v = v1, t += h;
  }
  return {0, t};  // overdamped: never separates within the horizon
}

double hertzDampingFor(double restitution) {
  if (restitution >= 1) return 0;
  double lo = 0, hi = 1;
  while (hertzCollision(hi).restitution > restitution && hi < 1e3) hi *= 2;
  for (int it = 0; it < 32; ++it) {
    const double mid = 0.5 * (lo + hi);
    (hertzCollision(mid).restitution > restitution ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ContactLaws deriveContactLaws(const sim::MaterialParams& m,
                              const sim::ModelApproximations& approximations, const DemParams& p) {
  require(p.model == "linear" || p.model == "hertz",
          "model must be \"linear\" or \"hertz\", not \"" + p.model + "\"");
  require(p.stiffness > 0, "stiffness k_n must be > 0 N/m");
  require(p.reference_speed > 0, "reference_speed must be > 0 m/s");
  require(p.time_step >= 0, "time_step must be >= 0 s (0: automatic)");
  require(p.steps_per_contact >= 1, "steps_per_contact must be >= 1");
  require(p.tangential_ratio > 0, "tangential_ratio must be > 0");
  require(p.skin > 0 && p.skin <= 1, "skin must be in (0, 1] sigma");
  // The approximations of the event-driven engine are not modelled here: a
  // DEM run must not silently ignore them.
  for (const auto& [on, key] :
       {std::pair{approximations.vertical_wall, "physics.vertical_wall = true"},
        std::pair{approximations.small_angle_bottom, "physics.small_angle_bottom = true"},
        std::pair{!m.spin, "physics.spin = false"}})
    require(!on, std::string(key) +
                     " is an approximation of the event-driven engine that the DEM does not "
                     "implement; use engine.method = \"event-driven\" or leave it at its default");
  require(p.max_overlap > 0 && p.max_overlap < 0.5, "max_overlap must be in (0, 0.5) sigma");
  require(p.speed_limit_factor > 1, "speed_limit_factor must be > 1");
  require(p.hit_interval >= 0, "hit_interval must be >= 0 s");
  for (double e : {m.restitution, m.bottom_restitution, m.wall_restitution})
    require(e > 0 && e <= 1,
            "restitution coefficients must be in (0, 1], got " + std::to_string(e));
  require(m.beta0 > -1 && m.beta0 <= 1, "beta0 must be in (-1, 1]");

  ContactLaws laws;
  const double m_pair = 0.5 * m.mass;
  const double k = p.stiffness;
  // Constant e: M2's e(v) equals epsilon above v0 = sqrt(g sigma) = 0.34 m/s,
  // i.e. at the typical impact speed (0.5 m/s); slower contacts, which M2
  // makes more elastic against inelastic collapse, keep epsilon here (soft
  // contacts cannot collapse: they turn into enduring contacts).
  if (p.model == "linear") {
    laws.model = NormalModel::Linear;
    laws.pair = linearLaw(k, m_pair, m.restitution);
    laws.bottom = linearLaw(k, m.mass, m.bottom_restitution);
    laws.wall = linearLaw(k, m.mass, m.wall_restitution);
    laws.shortest_contact_time = kPi * std::sqrt(m_pair / k);
  } else {
    laws.model = NormalModel::Hertz;
    // Same deepest overlap for a pair at the reference speed as the linear k_n:
    // v sqrt(m_eff/k_n) = (5 m_eff v^2 / (4 k_h))^(2/5).
    const double v = p.reference_speed;
    const double overlap = v * std::sqrt(m_pair / k);
    const double k_h = 5 * m_pair * v * v / (4 * std::pow(overlap, 2.5));
    laws.pair = hertzLaw(k_h, m_pair, m.restitution, v);
    laws.bottom = hertzLaw(k_h, m.mass, m.bottom_restitution, v);
    laws.wall = hertzLaw(k_h, m.mass, m.wall_restitution, v);
    laws.shortest_contact_time = hertzLaw(k_h, m_pair, 1.0, v).contact_time;
  }
  laws.tangential_stiffness = p.tangential_ratio * k;
  if (p.tangential_damping && m.beta0 < 1) {
    // A sticking contact is a tangential oscillator; its dashpot follows beta0
    // as the normal one follows e (beta0 <= 0: critically damped).
    const double zeta_t = m.beta0 > 0 ? linearDampingRatio(m.beta0) : 1.0;
    laws.pair_tangential_damping = 2 * zeta_t * std::sqrt(m.mass / 7 * laws.tangential_stiffness);
    laws.wall_tangential_damping =
        2 * zeta_t * std::sqrt(2 * m.mass / 7 * laws.tangential_stiffness);
  }
  if (m.bottom_restitution < 1)
    laws.bottom_traction = -m.mass * std::log(m.bottom_restitution) / laws.bottom.contact_time;
  laws.time_step = p.time_step > 0 ? p.time_step : laws.shortest_contact_time / p.steps_per_contact;
  return laws;
}

}  // namespace panflow::dem
