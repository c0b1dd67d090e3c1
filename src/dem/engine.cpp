#include "panflow/dem/engine.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "panflow/core/error.hpp"

namespace panflow::dem {
namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

bool finite(const Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

// Impact speed on the side wall or lid, in units of the pan's fastest wall
// speed, that the overlap advice plans for in a driven pan: the event-driven
// engine's particles above the bed reach 3.7 times the bound at the lid
// height, and meet a wall moving towards them (docs/model-choices.md).
constexpr double kFermiImpactFactor = 5;

int kindIndex(sim::EventKind k) {
  return static_cast<int>(k);
}

// Normal force (positive: repulsive) for overlap d > 0 and approach rate d'.
double normalForce(NormalModel model, const NormalLaw& law, double d, double rate) {
  if (model == NormalModel::Linear) return law.stiffness * d + law.damping * rate;
  const double root = std::sqrt(d);
  return law.stiffness * d * root + law.damping * std::sqrt(root) * rate;
}

// Cundall-Strack tangential force from the spring `spring` (kept in the
// tangent plane), the tangential slip velocity ut over the step h, and the
// Coulomb limit mu max(fn, 0) (the spring is cut back while sliding).
Vec3 tangentialForce(Vec3& spring, const Vec3& ut, const Vec3& normal, double fn, double kt,
                     double ct, double mu, double h) {
  const double length = spring.norm();
  spring -= spring.dot(normal) * normal;  // the contact plane turned: rotate, keep the length
  const double projected = spring.norm();
  if (projected > 0) spring *= length / projected;
  spring += ut * h;
  Vec3 ft = -kt * spring - ct * ut;
  const double limit = mu * std::max(fn, 0.0);
  const double f2 = ft.squaredNorm();
  if (f2 > limit * limit) {
    ft = f2 > 0 ? Vec3(ft * (limit / std::sqrt(f2))) : Vec3::Zero();
    spring = -(ft + ct * ut) / kt;
  }
  return ft;
}

}  // namespace

DemEngine::DemEngine(const sim::SimConfig& config, const sim::ParticleState& initial, double t0,
                     const DemParams& params)
    : config_(config),
      params_(params),
      laws_(deriveContactLaws(config.material, config.approximations, params)),
      kin_(config.pan),
      grid_(sim::CellGrid::forPan(config.pan, config.material, 1 + params.skin)),
      sigma_(config.material.sigma),
      half_sigma_(0.5 * config.material.sigma),
      mass_(config.material.mass),
      inertia_(config.material.mass * sigma_ * sigma_ / 10),
      now_(t0),
      r_(initial.position),
      v_(initial.velocity) {
  const std::size_t n = r_.size();
  if (v_.size() != n || (!initial.spin.empty() && initial.spin.size() != n))
    throw InputError("dem: the initial state has " + std::to_string(n) + " positions, " +
                     std::to_string(v_.size()) + " velocities and " +
                     std::to_string(initial.spin.size()) + " spins");
  w_ = initial.spin.empty() ? std::vector<Vec3>(n, Vec3::Zero()) : initial.spin;
  for (std::size_t i = 0; i < n; ++i)
    if (!finite(r_[i]) || !finite(v_[i]) || !finite(w_[i]))
      fail(FailureKind::Nan, static_cast<long>(i),
           "has a non-finite initial position, velocity or spin");

  // Speed limit (energy blow-up): the fastest wall point of the pan (M1:
  // |C'| = A_c omega, |Omega| = 2 omega sin(gamma/2) at up to R + H from C).
  const auto& pan = config.pan;
  const double g = config.material.gravity;
  const sim::PanPose pose0 = kin_.pose(t0);
  double fall = pan.has_lid ? pan.lid_height : 20 * sigma_;
  double fastest2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!pan.has_lid) fall = std::max(fall, pose0.normal.dot(r_[i]) - kin_.bottomOffset());
    fastest2 = std::max(fastest2, v_[i].squaredNorm());
  }
  const double omega = kin_.omega();
  const double wall_speed = std::max(
      pan.orbit_radius * omega + 2 * omega * std::sin(0.5 * pan.tilt) * (pan.radius + fall),
      std::sqrt(g * sigma_));
  fastest_wall_speed_ = wall_speed;
  const double fast = params.speed_limit_factor * wall_speed;
  speed_limit2_ = fast * fast + 2 * std::abs(g) * fall + 4 * fastest2;
  hit_interval_ = params.hit_interval > 0 ? params.hit_interval
                  : omega > 0             ? 0.01 * kin_.period()
                                          : 1e-3;

  force_.assign(n, Vec3::Zero());
  torque_.assign(n, Vec3::Zero());
  wall_spring_.assign(n, Vec3::Zero());
  lid_spring_.assign(n, Vec3::Zero());
  boundary_touch_.assign(n, 0);
  boundary_impact_.assign(n, Vec3::Zero());
  segments_.assign(n, BottomSegment{});
  cell_begin_.assign(grid_.cellCount() + 1, 0);
  nbr_begin_.assign(n + 1, 0);
  buildNeighbours();
  computeForces(0);  // the forces of the first half kick; checks the initial state
}

void DemEngine::advanceTo(double t) {
  if (t < now_)
    throw Error("dem: advanceTo(" + fmt(t) + ") is before the current time " + fmt(now_));
  const double dt = laws_.time_step;
  while (now_ < t) {
    // A remainder within round-off of dt is taken as one full step onto t.
    if (t - now_ <= dt * (1 + 1e-9)) {
      step(t - now_);
      now_ = t;
    } else {
      step(dt);
    }
  }
}

void DemEngine::step(double h) {
  // Velocity Verlet (kick-drift-kick): symplectic, second order for the
  // conservative forces; the dashpots use the half-step velocities.
  const std::size_t n = r_.size();
  const double kick = 0.5 * h / mass_, spin_kick = 0.5 * h / inertia_;
  const double rebuild2 = 0.25 * params_.skin * params_.skin * sigma_ * sigma_;
  bool rebuild = false;
  for (std::size_t i = 0; i < n; ++i) {
    v_[i] += kick * force_[i];
    w_[i] += spin_kick * torque_[i];
    r_[i] += h * v_[i];
    rebuild = rebuild || (r_[i] - r_at_build_[i]).squaredNorm() > rebuild2;
  }
  now_ += h;
  if (rebuild) buildNeighbours();
  computeForces(h);
  for (std::size_t i = 0; i < n; ++i) {
    v_[i] += kick * force_[i];
    w_[i] += spin_kick * torque_[i];
    if (!finite(v_[i]) || !finite(w_[i]) || !finite(r_[i]))
      fail(FailureKind::Nan, static_cast<long>(i), "has a non-finite position, velocity or spin");
    const double speed2 = std::max(v_[i].squaredNorm(), (half_sigma_ * w_[i]).squaredNorm());
    if (speed2 > speed_limit2_)
      fail(FailureKind::Energy, static_cast<long>(i),
           "moves at " + fmt(std::sqrt(speed2)) + " m/s (centre or surface), above the limit " +
               fmt(speedLimit()) +
               " m/s (dem.speed_limit_factor = " + fmt(params_.speed_limit_factor) +
               " x the pan's fastest wall speed or sqrt(g sigma), with free fall from the "
               "lid): the energy blows up. " +
               stepAdvice());
  }
  ++steps_;
}

void DemEngine::computeForces(double h) {
  const std::size_t n = r_.size();
  const Vec3 gravity(0, 0, -mass_ * config_.material.gravity);
  for (std::size_t i = 0; i < n; ++i) {
    force_[i] = gravity;
    torque_[i].setZero();
  }
  const double sigma2 = sigma_ * sigma_;
  const double mu = config_.material.friction;
  const double kt = laws_.tangential_stiffness, ct = laws_.pair_tangential_damping;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t k = nbr_begin_[i]; k < nbr_begin_[i + 1]; ++k) {
      const std::uint32_t j = nbr_j_[k];
      const Vec3 d = r_[i] - r_[j];
      const double dist2 = d.squaredNorm();
      if (dist2 >= sigma2) {
        nbr_spring_[k].setZero();
        nbr_touch_[k] = 0;
        continue;
      }
      const double dist = std::sqrt(dist2);
      const Vec3 normal = d / dist;  // M2.1: n = (r1 - r2)/|r1 - r2|
      const double overlap = sigma_ - dist;
      // M2.1: relative velocity of the contact points, here at the midpoint
      // (arm dist/2 instead of sigma/2: angular momentum is then conserved
      // exactly; the two differ by at most max_overlap/2).
      const double arm = 0.5 * dist;
      const Vec3 u = v_[i] - v_[j] - arm * (w_[i] + w_[j]).cross(normal);
      const double un = u.dot(normal);
      if (!nbr_touch_[k]) {
        nbr_touch_[k] = 1;
        nbr_impact_[k] = -un;
        ++counts_.by_kind[kindIndex(sim::EventKind::Pair)];
      }
      checkOverlap(overlap, i, j, -un, nbr_impact_[k]);
      const double fn = normalForce(laws_.model, laws_.pair, overlap, -un);
      const Vec3 ft = tangentialForce(nbr_spring_[k], u - un * normal, normal, fn, kt, ct, mu, h);
      const Vec3 f = fn * normal + ft;
      force_[i] += f;
      force_[j] -= f;
      const Vec3 tq = -arm * normal.cross(ft);  // equal on both (M2.1)
      torque_[i] += tq;
      torque_[j] += tq;
    }
  }
  const sim::PanPose pose = kin_.pose(now_);
  if (config_.engine.record_bottom_hits) pan_to_lab_ = kin_.orientation(pose);
  for (std::uint32_t i = 0; i < n; ++i) boundaryForces(i, pose, h);
}

void DemEngine::boundaryForces(std::uint32_t i, const sim::PanPose& pose, double h) {
  const Vec3& r = r_[i];
  const Vec3& n = pose.normal;
  const auto& pan = config_.pan;
  const double mu = config_.material.friction;
  const double kt = laws_.tangential_stiffness, ct = laws_.wall_tangential_damping;
  std::uint8_t touch = 0;
  // Marks contact `bit` as touching; returns its impact speed (set from the
  // approach rate when the contact begins).
  auto begin = [&](int bit, sim::EventKind kind, double approach) {
    touch |= static_cast<std::uint8_t>(1 << bit);
    if (!(boundary_touch_[i] & (1 << bit))) {
      ++counts_.by_kind[kindIndex(kind)];
      boundary_impact_[i][bit] = approach;
    }
    return boundary_impact_[i][bit];
  };

  // Bottom (M1: the plane n.x = bottomOffset()), rough (M2.3).
  const double height = n.dot(r) - kin_.bottomOffset();
  if (height < 0)
    fail(FailureKind::Escape, i, "is below the bottom plane (" + fmt(-height / sigma_) + " sigma)");
  if (height < half_sigma_) {
    const Vec3 contact = r - height * n;                                   // on the bottom plane
    const Vec3 u = v_[i] - sim::PanKinematics::velocityAt(pose, contact);  // centre, as M2.3
    const double un = u.dot(n);
    checkOverlap(half_sigma_ - height, i, -1, -un, begin(0, sim::EventKind::Bottom, -un));
    const double fn = normalForce(laws_.model, laws_.bottom, half_sigma_ - height, -un);
    // Traction on the centre, no torque: one impact scales the tangential
    // relative velocity by epsilon_b, like M2.3's uniform scaling.
    force_[i] += fn * n - laws_.bottom_traction * (u - un * n);
    if (config_.engine.record_bottom_hits) recordBottom(i, pose, contact, fn * h);
  } else if (segments_[i].open) {
    flushSegment(i);
  }

  // Side wall (M1: cylinder of radius R about the axis through C along n)
  // and lid: M2.2 against an infinite mass, the contact point on the wall's
  // surface (sigma/2 - overlap from the centre).
  auto wallContact = [&](const Vec3& inward, double overlap, Vec3& spring, long which, int bit,
                         sim::EventKind kind) {
    const double arm = half_sigma_ - overlap;
    const Vec3 contact = r - arm * inward;
    const Vec3 u =
        v_[i] - arm * w_[i].cross(inward) - sim::PanKinematics::velocityAt(pose, contact);
    const double un = u.dot(inward);
    checkOverlap(overlap, i, which, -un, begin(bit, kind, -un));
    const double fn = normalForce(laws_.model, laws_.wall, overlap, -un);
    const Vec3 ft = tangentialForce(spring, u - un * inward, inward, fn, kt, ct, mu, h);
    force_[i] += fn * inward + ft;
    torque_[i] += -arm * inward.cross(ft);
  };
  const Vec3 p = r - pose.centre;
  const Vec3 radial = p - p.dot(n) * n;
  const double rho = radial.norm();
  if (rho > pan.radius)
    fail(FailureKind::Escape, i,
         "is outside the side wall (" + fmt((rho - pan.radius) / sigma_) + " sigma)");
  if (rho + half_sigma_ > pan.radius) {
    wallContact(-radial / rho, rho + half_sigma_ - pan.radius, wall_spring_[i], -2, 1,
                sim::EventKind::Wall);
  } else {
    wall_spring_[i].setZero();
  }
  if (pan.has_lid) {
    const double below_lid = kin_.bottomOffset() + pan.lid_height - n.dot(r);
    if (below_lid < 0)
      fail(FailureKind::Escape, i, "is above the lid (" + fmt(-below_lid / sigma_) + " sigma)");
    if (below_lid < half_sigma_) {
      wallContact(-n, half_sigma_ - below_lid, lid_spring_[i], -3, 2, sim::EventKind::Lid);
    } else {
      lid_spring_[i].setZero();
    }
  }
  boundary_touch_[i] = touch;
}

void DemEngine::recordBottom(std::uint32_t i, const sim::PanPose& pose, const Vec3& contact,
                             double impulse) {
  BottomSegment& s = segments_[i];
  if (s.open && now_ - s.start >= hit_interval_) flushSegment(i);
  if (!s.open) s = BottomSegment{true, now_};
  // Position and time weighted by the repulsive part of the impulse (the
  // linear dashpot pulls briefly at the end of a contact).
  const Vec3 at = pan_to_lab_.transpose() * (contact - pose.centre);
  const double weight = std::max(impulse, 0.0);
  s.impulse += impulse;
  s.steps += 1;
  s.x += at.x();
  s.y += at.y();
  s.t += now_;
  s.weight += weight;
  s.wt += weight * now_;
  s.wx += weight * at.x();
  s.wy += weight * at.y();
}

void DemEngine::flushSegment(std::uint32_t i) {
  BottomSegment& s = segments_[i];
  if (s.weight > 0)
    hits_.push_back({s.wt / s.weight, s.wx / s.weight, s.wy / s.weight, s.impulse});
  else if (s.steps > 0)  // only pulling steps: plain means
    hits_.push_back({s.t / s.steps, s.x / s.steps, s.y / s.steps, s.impulse});
  s.open = false;
}

void DemEngine::buildNeighbours() {
  // Cells of the fixed grid over the pan's reach (sim/cell_grid.hpp), edge
  // >= sigma + skin, so that only neighbouring cells hold pairs in range.
  const std::size_t n = r_.size();
  const double cutoff = sigma_ * (1 + params_.skin);
  std::fill(cell_begin_.begin(), cell_begin_.end(), 0);
  cell_of_.resize(n);
  sorted_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    int c[3];
    grid_.locate(r_[i], c);  // clamped into the grid (open top, escapes)
    cell_of_[i] = grid_.index(c[0], c[1], c[2]);
    ++cell_begin_[cell_of_[i] + 1];
  }
  for (std::size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
  cell_fill_.assign(cell_begin_.begin(), cell_begin_.end() - 1);
  for (std::uint32_t i = 0; i < n; ++i)
    sorted_[cell_fill_[cell_of_[i]]++] = i;  // ascending i per cell

  // The new list is built in the scratch arrays, then swapped in.
  std::vector<std::uint32_t>& begin = scratch_begin_;
  std::vector<std::uint32_t>& js = scratch_j_;
  std::vector<Vec3>& springs = scratch_spring_;
  std::vector<std::uint8_t>& touch = scratch_touch_;
  std::vector<double>& impacts = scratch_impact_;
  begin.assign(n + 1, 0);
  js.clear();
  springs.clear();
  touch.clear();
  impacts.clear();
  const double cut2 = cutoff * cutoff;
  for (std::uint32_t i = 0; i < n; ++i) {
    begin[i] = static_cast<std::uint32_t>(js.size());
    const std::uint32_t ci = cell_of_[i];
    grid_.forEachNeighbourCell(static_cast<int>(ci), [&](int c) {
      for (std::uint32_t s = cell_begin_[c]; s < cell_begin_[c + 1]; ++s) {
        const std::uint32_t j = sorted_[s];
        if (j > i && (r_[i] - r_[j]).squaredNorm() < cut2) js.push_back(j);
      }
    });
    std::sort(js.begin() + begin[i], js.end());
    // Carry the tangential springs of pairs that stay in the list over.
    std::uint32_t old = nbr_begin_[i];
    const std::uint32_t old_end = nbr_begin_[i + 1];
    for (std::size_t k = begin[i]; k < js.size(); ++k) {
      while (old < old_end && nbr_j_[old] < js[k]) ++old;
      const bool kept = old < old_end && nbr_j_[old] == js[k];
      springs.push_back(kept ? nbr_spring_[old] : Vec3::Zero());
      touch.push_back(kept ? nbr_touch_[old] : 0);
      impacts.push_back(kept ? nbr_impact_[old] : 0.0);
    }
  }
  begin[n] = static_cast<std::uint32_t>(js.size());
  nbr_begin_.swap(begin);
  nbr_j_.swap(js);
  nbr_spring_.swap(springs);
  nbr_touch_.swap(touch);
  nbr_impact_.swap(impacts);
  r_at_build_ = r_;
  ++counts_.by_kind[kindIndex(sim::EventKind::Rebuild)];
}

void DemEngine::checkOverlap(double overlap, std::uint32_t i, long partner, double approach,
                             double impact) {
  max_overlap_seen_ = std::max(max_overlap_seen_, overlap);
  if (overlap <= params_.max_overlap * sigma_) return;
  const std::string with = partner >= 0    ? "particle " + std::to_string(partner)
                           : partner == -1 ? std::string("the bottom")
                           : partner == -2 ? std::string("the side wall")
                                           : std::string("the lid");
  const NormalLaw& law = partner >= 0 ? laws_.pair : partner == -1 ? laws_.bottom : laws_.wall;
  std::string why;
  if (laws_.time_step > laws_.shortest_contact_time / 10) {
    why = stepAdvice();
  } else {
    // A resolved contact: the spring itself is too soft for this impact or
    // load. The impact speed is the approach rate when the contact began:
    // near the deepest point the current rate is far below it.
    const double g = config_.material.gravity;
    const double v = std::max(impact, std::abs(approach));
    // Undamped deepest overlap of an impact at speed u; it scales as k^-1/2
    // for both laws (Hertz: k_h ~ k^5/4), which gives the stiffness that
    // takes it.
    auto sinkAt = [&](double u) {
      return laws_.model == NormalModel::Linear
                 ? u * std::sqrt(law.mass / law.stiffness)
                 : std::pow(1.25 * law.mass * u * u / law.stiffness, 0.4);
    };
    auto stiffnessFor = [&](double u) {
      const double ratio = sinkAt(u) / (params_.max_overlap * sigma_);
      return params_.stiffness * ratio * ratio;
    };
    const double sink = sinkAt(v);
    why = "k_n = " + fmt(params_.stiffness) + " N/m is too soft: an impact at " + fmt(v) +
          " m/s sinks about " + fmt(sink / sigma_) + " sigma, and each particle's weight on a " +
          "contact m g/k_n = " + fmt(mass_ * g / params_.stiffness / sigma_) +
          " sigma (a deep bed multiplies it); raise dem.stiffness (the default time step "
          "follows the contact time)";
    if (sink > params_.max_overlap * sigma_)
      why += ", to >= " + fmt(stiffnessFor(v)) + " N/m for this impact";
    why += ".";
    if (partner < -1 && kin_.omega() > 0) {
      // M2.2's side wall and lid are elastic and move with the pan: a real
      // property of the model, not an energy error of the contact (tests/dem,
      // DemMovingWall).
      const double fermi = kFermiImpactFactor * fastest_wall_speed_;
      why +=
          " Not an energy error of the contact (it returns the impact speed in the wall's "
          "frame): the side wall and lid are elastic (M2.2) and move at up to " +
          fmt(fastest_wall_speed_) +
          " m/s (M1), so a particle above the bed can leave each bounce up to twice that "
          "faster and speeds up bounce after bounce (Fermi acceleration), in the "
          "event-driven engine as well";
      if (stiffnessFor(fermi) > params_.stiffness)
        why += ". Impacts of up to " + fmt(kFermiImpactFactor) + " times the wall speed (" +
               fmt(fermi) + " m/s) need dem.stiffness >= " + fmt(stiffnessFor(fermi)) + " N/m";
      why += "; engine.method = \"event-driven\" resolves them exactly.";
    }
  }
  fail(FailureKind::Overlap, i,
       "overlaps " + with + " by " + fmt(overlap / sigma_) + " sigma (limit dem.max_overlap = " +
           fmt(params_.max_overlap) + " sigma), impact speed " + fmt(impact) +
           " m/s (approach now " + fmt(approach) + " m/s). " + why);
}

std::string DemEngine::stepAdvice() const {
  const double tc = laws_.shortest_contact_time;
  if (laws_.time_step <= tc / 10)
    return "dt = " + fmt(laws_.time_step) + " s resolves the contact time t_c = " + fmt(tc) +
           " s of k_n = " + fmt(params_.stiffness) +
           " N/m; look for a wall moving faster than the contacts can follow or an initial "
           "state far from rest, or raise dem.speed_limit_factor if such speeds are real.";
  return "dt = " + fmt(laws_.time_step) + " s is too large for k_n = " + fmt(params_.stiffness) +
         " N/m: contact time t_c = " + fmt(tc) + " s (" + fmt(tc / laws_.time_step) +
         " steps per contact); use dt <= t_c/10 = " + fmt(tc / 10) +
         " s (dem.time_step = 0 takes t_c/dem.steps_per_contact, default t_c/25).";
}

void DemEngine::fail(FailureKind kind, long particle, const std::string& what) const {
  throw PhysicsError(kind, particle, now_,
                     "dem " + std::string(nameOf(kind)) + ": particle " + std::to_string(particle) +
                         " at t = " + fmt(now_) + " s " + what);
}

sim::Frame DemEngine::takeFrame() {
  sim::Frame f;
  f.time = now_;
  f.drive_time = kin_.driveTime(now_);
  f.pan_phase = kin_.phase(now_);
  f.position = r_;
  f.velocity = v_;
  f.spin = w_;
  f.counts = counts_;
  // Contacts still open are cut here and continue as new records.
  for (std::uint32_t i = 0; i < segments_.size(); ++i)
    if (segments_[i].open) flushSegment(i);
  std::stable_sort(
      hits_.begin(), hits_.end(),
      [](const sim::BottomHit& a, const sim::BottomHit& b) { return a.time < b.time; });
  f.bottom_hits = std::move(hits_);
  hits_.clear();
  return f;
}

}  // namespace panflow::dem
