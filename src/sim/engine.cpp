#include "panflow/sim/engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "panflow/core/error.hpp"

namespace panflow::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

bool finite(const Vec3& x) { return std::isfinite(x.x()) && std::isfinite(x.y()) && std::isfinite(x.z()); }
}  // namespace

// ---------------------------------------------------------------- cell grid

CellGrid CellGrid::forPan(const PanParams& pan, const MaterialParams& m, double cell_factor) {
  CellGrid g;
  const double s = m.sigma;
  const double tilt = std::tan(pan.tilt);
  const double height = pan.has_lid ? pan.lid_height : 20 * s;
  // Horizontal reach: the orbit, the radius, and the tilted axis's lean at the top.
  const double half = pan.radius + pan.orbit_radius + (height + s) * std::sin(pan.tilt) + s;
  const double z_lo = -(pan.radius + 2 * pan.orbit_radius + s) * tilt - s;
  const double z_hi = height / std::cos(pan.tilt) + (pan.radius + 2 * pan.orbit_radius + s) * tilt + s;
  const double edge = s * std::max(cell_factor, 1.0);
  g.origin = Vec3(-half, -half, z_lo);
  const double extent[3] = {2 * half, 2 * half, z_hi - z_lo};
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = std::max(1, static_cast<int>(std::floor(extent[a] / edge)));
    g.size[a] = extent[a] / g.dims[a];
  }
  g.open_top = !pan.has_lid;
  return g;
}

bool CellGrid::locate(const Vec3& r, int out[3]) const {
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    // Stay in double until the range check: a huge coordinate must not
    // overflow the cast.
    double k = std::floor((r[a] - origin[a]) / size[a]);
    if (a == 2 && open_top && k >= dims[2]) k = dims[2] - 1;
    if (!(k >= 0 && k < dims[a])) inside = false;
    out[a] = static_cast<int>(std::clamp(std::isfinite(k) ? k : 0.0, 0.0, double(dims[a] - 1)));
  }
  return inside;
}

// ------------------------------------------------------------------- engine

Engine::Engine(const SimConfig& config, const ParticleState& initial, double start_time)
    : config_(config),
      kin_(config.pan),
      bounds_(kin_, config.material, config.engine.root_tolerance * config.material.sigma),
      rules_(CollisionRules::fromParams(config.material)),
      grid_(CellGrid::forPan(config.pan, config.material, config.engine.cell_factor)),
      now_(start_time),
      drive_on_(false) {
  const std::size_t n = initial.position.size();
  if (n == 0) throw Error("engine: no particles");
  if (initial.velocity.size() != n || initial.spin.size() != n)
    throw Error("engine: initial state arrays differ in length");
  horizon_ = std::isfinite(kin_.period()) ? config.engine.horizon_fraction * kin_.period() : 1.0;
  state_.resize(n);
  // Smooth spheres (MaterialParams::spin false) carry no spin: a snapshot from
  // a rough run must not bring stale spins along.
  const bool spin = config.material.spin;
  for (std::size_t i = 0; i < n; ++i)
    state_[i] = {initial.position[i], initial.velocity[i],
                 spin ? initial.spin[i] : Vec3(Vec3::Zero()), now_};
  events_.assign(n, Event{kInf, -1, 0, EventKind::Recheck});
  count_.assign(n, 0);
  storm_.assign(n, StormWindow{});
  last_collision_.assign(n, -kInf);
  if (config.engine.reference_queue)
    queue_ = std::make_unique<ReferenceQueue>();
  else
    queue_ = std::make_unique<HeapQueue>();
  buildCells();
  drive_on_ = now_ >= config_.pan.drive_start;
  validateAll();  // the initial state must be valid whatever the mode
  predictAll();
}

Engine::~Engine() = default;

void Engine::buildCells() {
  const std::size_t n = state_.size();
  head_.assign(grid_.cellCount(), -1);
  next_.assign(n, -1);
  prev_.assign(n, -1);
  cell_.assign(n, -1);
  cell_xyz_.assign(3 * n, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    int c[3];
    if (!finite(state_[i].r) || !finite(state_[i].v) || !finite(state_[i].w))
      throw PhysicsError("nan", i, now_,
                         "particle " + std::to_string(i) + " has a non-finite initial position, "
                         "velocity or spin");
    if (!grid_.locate(state_[i].r, c))
      throw PhysicsError("escape", i, now_,
                         "particle " + std::to_string(i) + " at (" + fmt(state_[i].r.x()) + ", " +
                             fmt(state_[i].r.y()) + ", " + fmt(state_[i].r.z()) +
                             ") m is outside the pan's reach");
    for (int a = 0; a < 3; ++a) cell_xyz_[3 * i + a] = static_cast<std::int16_t>(c[a]);
    cellInsert(i, grid_.index(c[0], c[1], c[2]));
  }
}

void Engine::cellInsert(std::uint32_t i, int cell) {
  cell_[i] = cell;
  prev_[i] = -1;
  next_[i] = head_[cell];
  if (head_[cell] >= 0) prev_[head_[cell]] = static_cast<std::int32_t>(i);
  head_[cell] = static_cast<std::int32_t>(i);
}

void Engine::cellRemove(std::uint32_t i) {
  if (prev_[i] >= 0)
    next_[prev_[i]] = next_[i];
  else
    head_[cell_[i]] = next_[i];
  if (next_[i] >= 0) prev_[next_[i]] = prev_[i];
  cell_[i] = -1;
}

const PanPose& Engine::poseNow() {
  if (pose_time_ != now_) {
    pose_now_ = kin_.pose(now_);
    pose_time_ = now_;
  }
  return pose_now_;
}

void Engine::advanceParticle(std::uint32_t i, double t) {
  Particle& p = state_[i];
  const double dt = t - p.t;
  if (dt == 0) return;
  const double g = config_.material.gravity;
  p.r += p.v * dt;
  p.r.z() -= 0.5 * g * dt * dt;
  p.v.z() -= g * dt;
  p.t = t;
}

double Engine::pairTime(std::uint32_t i, std::uint32_t j) const {
  // Gravity cancels in the relative motion (M3): a quadratic in time.
  const Particle& pi = state_[i];  // already at now_
  const Particle& pj = state_[j];
  const double g = config_.material.gravity;
  const double dtj = now_ - pj.t;
  Vec3 dr = pi.r - pj.r - pj.v * dtj;
  dr.z() += 0.5 * g * dtj * dtj;
  Vec3 dv = pi.v - pj.v;
  dv.z() += g * dtj;
  const double b = dr.dot(dv);
  if (b >= 0) return kInf;
  const double sigma = config_.material.sigma;
  const double c = dr.squaredNorm() - sigma * sigma;
  if (c <= 0) return now_;  // touching or overlapping by round-off, approaching
  const double a = dv.squaredNorm();
  const double disc = b * b - a * c;
  if (disc <= 0) return kInf;
  return now_ + c / (-b + std::sqrt(disc));
}

void Engine::predict(std::uint32_t i) {
  advanceParticle(i, now_);
  const Particle& p = state_[i];
  // Root searches never cross the drive start (the gap functions change there).
  double limit = now_ + horizon_;
  if (!drive_on_) limit = std::min(limit, std::max(config_.pan.drive_start, now_));
  Event best{limit, -1, 0, EventKind::Recheck};

  // Cell crossing (engine notes: vertical faces under gravity).
  {
    const std::int16_t* c = &cell_xyz_[3 * i];
    for (int a = 0; a < 2; ++a) {
      const double va = p.v[a];
      if (va == 0) continue;
      const double lo = grid_.origin[a] + c[a] * grid_.size[a];
      const double face = va > 0 ? lo + grid_.size[a] : lo;
      const double t = now_ + std::max((face - p.r[a]) / va, 0.0);
      if (t < best.time) best = {t, 2 * a + (va > 0 ? 1 : 0), 0, EventKind::Cell};
    }
    const double g = config_.material.gravity;
    const double lo = grid_.origin.z() + c[2] * grid_.size.z();
    const bool top_open = grid_.open_top && c[2] == grid_.dims[2] - 1;
    const double hi = top_open ? kInf : lo + grid_.size.z();
    const double vz = p.v.z(), z = p.r.z();
    double t = kInf;
    int dir = 4;
    if (g == 0) {
      if (vz > 0 && !top_open) t = (hi - z) / vz, dir = 5;
      if (vz < 0) t = (lo - z) / vz, dir = 4;
    } else {
      const double disc_up = vz * vz - 2 * g * (hi - z);
      if (vz > 0 && !top_open && disc_up >= 0) {
        t = 2 * (hi - z) / (vz + std::sqrt(disc_up));  // earliest root
        dir = 5;
      } else {
        const double disc = std::max(vz * vz + 2 * g * (z - lo), 0.0);
        t = (vz + std::sqrt(disc)) / g;  // later root: always reached
        dir = 4;
      }
    }
    t = now_ + std::max(t, 0.0);
    if (t < best.time) best = {t, dir, 0, EventKind::Cell};
  }

  // Pairs: the 27 neighbouring cells, or everybody when testing the grid.
  if (config_.engine.all_pairs) {
    for (std::uint32_t j = 0; j < state_.size(); ++j) {
      if (j == i) continue;
      const double t = pairTime(i, j);
      if (t < best.time) best = {t, static_cast<std::int32_t>(j), count_[j], EventKind::Pair};
    }
  } else {
    const std::int16_t* c = &cell_xyz_[3 * i];
    const int z0 = std::max(c[2] - 1, 0), z1 = std::min(c[2] + 1, grid_.dims[2] - 1);
    const int y0 = std::max(c[1] - 1, 0), y1 = std::min(c[1] + 1, grid_.dims[1] - 1);
    const int x0 = std::max(c[0] - 1, 0), x1 = std::min(c[0] + 1, grid_.dims[0] - 1);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          for (std::int32_t j = head_[grid_.index(x, y, z)]; j >= 0; j = next_[j]) {
            if (static_cast<std::uint32_t>(j) == i) continue;
            const double t = pairTime(i, j);
            if (t < best.time) best = {t, j, count_[j], EventKind::Pair};
          }
  }

  // Moving boundaries, searched only up to the best event so far (M3).
  const Ballistic flight{p.r, p.v, now_, config_.material.gravity};
  const FlightStart start = bounds_.start(flight, poseNow());
  static constexpr Boundary kBoundaries[] = {Boundary::Bottom, Boundary::Wall, Boundary::Lid};
  static constexpr EventKind kKinds[] = {EventKind::Bottom, EventKind::Wall, EventKind::Lid};
  for (int k = 0; k < 3; ++k) {
    if (kBoundaries[k] == Boundary::Lid && !bounds_.hasLid()) continue;
    const RootResult r = bounds_.firstContact(kBoundaries[k], flight, best.time, start);
    root_iterations_ += r.iterations;
    if (r.contact)
      best = {r.time, -1, 0, kKinds[k]};
    else if (r.time < best.time)
      best = {r.time, -1, 0, EventKind::Recheck};  // search gave up: look again there
  }

  events_[i] = best;
  queue_->update(i, best.time);
}

void Engine::predictAll() {
  std::vector<double> times(state_.size(), kInf);
  queue_->reset(times);
  for (std::uint32_t i = 0; i < state_.size(); ++i) predict(i);
}

void Engine::startDrive() {
  drive_on_ = true;
  pose_time_ = -1e300;
  predictAll();
}

void Engine::advanceTo(double t) {
  if (t < now_) throw Error("engine: advanceTo(" + fmt(t) + ") is before the current time " + fmt(now_));
  for (;;) {
    if (!drive_on_ && config_.pan.drive_start <= t && queue_->topTime() >= config_.pan.drive_start) {
      now_ = config_.pan.drive_start;
      startDrive();
      continue;
    }
    const std::uint32_t i = queue_->top();
    const double te = events_[i].time;
    if (te > t) break;
    if (te < now_) {
      // Time must never go backwards: an event predicted in the past is a bug
      // in a prediction, not something to paper over.
      if (te < now_ - 1e-12 * std::max(1.0, std::abs(now_)))
        throw PhysicsError("time", i, now_,
                           std::string("time went backwards: ") + eventKindName(events_[i].kind) +
                               " event of particle " + std::to_string(i) + " at t = " + fmt(te) +
                               " s, after t = " + fmt(now_) + " s");
    } else {
      now_ = te;
    }
    processEvent(i);
  }
  now_ = t;
}

void Engine::processEvent(std::uint32_t i) {
  const Event ev = events_[i];
  switch (ev.kind) {
    case EventKind::Pair: {
      const auto j = static_cast<std::uint32_t>(ev.partner);
      if (count_[j] != ev.partner_count) {  // partner moved on: stale prediction
        ++counts_.stale;
        predict(i);
        return;
      }
      collidePair(i, j);
      return;
    }
    case EventKind::Bottom:
      collideBoundary(i, Boundary::Bottom);
      return;
    case EventKind::Wall:
      collideBoundary(i, Boundary::Wall);
      return;
    case EventKind::Lid:
      collideBoundary(i, Boundary::Lid);
      return;
    case EventKind::Cell:
      crossCell(i, ev.partner);
      return;
    case EventKind::Recheck:
    default:
      ++counts_.by_kind[static_cast<int>(EventKind::Recheck)];
      predict(i);
      return;
  }
}

void Engine::collidePair(std::uint32_t i, std::uint32_t j) {
  advanceParticle(i, now_);
  advanceParticle(j, now_);
  Particle& a = state_[i];
  Particle& b = state_[j];
  const Vec3 n = (a.r - b.r).normalized();
  PairState s{a.v, a.w, b.v, b.w};
  const double tc = config_.material.tc_time;
  const bool elastic = tc > 0 && (now_ - last_collision_[i] < tc || now_ - last_collision_[j] < tc);
  last_collision_[i] = last_collision_[j] = now_;
  counts_.tc_elastic += elastic;
  if (elastic ? rules_.elasticPair(n, s) : rules_.pair(n, s)) {
    a.v = s.v1, a.w = s.w1, b.v = s.v2, b.w = s.w2;
  }
  ++counts_.by_kind[static_cast<int>(EventKind::Pair)];
  ++count_[i];
  ++count_[j];
  noteCollision(i, EventKind::Pair);
  noteCollision(j, EventKind::Pair);
  checkParticle(i, "pair collision");
  checkParticle(j, "pair collision");
  predict(i);
  predict(j);
}

void Engine::collideBoundary(std::uint32_t i, Boundary b) {
  advanceParticle(i, now_);
  Particle& p = state_[i];
  const PanPose& pose = poseNow();
  const Vec3 n = bounds_.inwardNormal(b, pose, p.r);
  const Vec3 contact = p.r - 0.5 * config_.material.sigma * n;
  const Vec3 wall_velocity = bounds_.surfaceVelocity(b, pose, contact, n);  // M1, or approximated
  EventKind kind;
  const double tc = config_.material.tc_time;
  const bool elastic = tc > 0 && now_ - last_collision_[i] < tc;
  last_collision_[i] = now_;
  counts_.tc_elastic += elastic;
  if (b == Boundary::Bottom) {
    const Vec3 before = p.v;
    rules_.bottomRule(n, wall_velocity, p.v, elastic);  // M2.3
    kind = EventKind::Bottom;
    if (config_.engine.record_bottom_hits) {
      const Vec3 at = kin_.toPan(pose, contact);
      hits_.push_back({now_, at.x(), at.y(), config_.material.mass * (p.v - before).dot(n)});
    }
  } else {
    if (elastic)
      rules_.elasticWall(n, wall_velocity, p.v);
    else
      rules_.wall(n, wall_velocity, p.v, p.w);  // M2.2
    kind = b == Boundary::Wall ? EventKind::Wall : EventKind::Lid;
  }
  ++counts_.by_kind[static_cast<int>(kind)];
  ++count_[i];
  noteCollision(i, kind);
  checkParticle(i, eventKindName(kind));
  predict(i);
}

void Engine::crossCell(std::uint32_t i, int direction) {
  advanceParticle(i, now_);
  const int axis = direction / 2;
  const int step = direction % 2 ? 1 : -1;
  std::int16_t* c = &cell_xyz_[3 * i];
  const int k = c[axis] + step;
  if (k < 0 || k >= grid_.dims[axis]) {
    static const char* axes = "xyz";
    const Vec3& r = state_[i].r;
    throw PhysicsError("escape", i, now_,
                       "particle " + std::to_string(i) + " escaped the pan at t = " + fmt(now_) +
                           " s: it left the cell grid along " + (step > 0 ? "+" : "-") +
                           axes[axis] + " at (" + fmt(r.x()) + ", " + fmt(r.y()) + ", " +
                           fmt(r.z()) + ") m, which no particle inside the pan can reach");
  }
  cellRemove(i);
  c[axis] = static_cast<std::int16_t>(k);
  cellInsert(i, grid_.index(c[0], c[1], c[2]));
  ++counts_.by_kind[static_cast<int>(EventKind::Cell)];
  predict(i);
}

void Engine::noteCollision(std::uint32_t i, EventKind kind) {
  StormWindow& w = storm_[i];
  if (now_ - w.start > config_.engine.storm_window) {
    w = StormWindow{};
    w.start = now_;
  }
  ++w.events;
  ++w.by_kind[kind == EventKind::Pair ? 0 : kind == EventKind::Bottom ? 1 : 2];
  if (w.events <= static_cast<std::uint32_t>(config_.engine.storm_events)) return;
  // A particle colliding this often is in inelastic collapse or stuck in
  // round-off at the bottom (model.md M2, M2.3): stop with a diagnosis.
  const auto& m = config_.material;
  std::ostringstream d;
  d << "event storm: particle " << i << " took part in " << w.events << " collisions within "
    << fmt(now_ - w.start) << " s up to t = " << fmt(now_) << " s (" << w.by_kind[0] << " pair, "
    << w.by_kind[1] << " bottom, " << w.by_kind[2] << " wall/lid). ";
  if (w.by_kind[1] >= w.by_kind[0] && w.by_kind[1] >= w.by_kind[2])
    d << "Mostly bottom collisions: round-off at the bottom (model.md M2.3), bottom restitution "
         "epsilon_b = "
      << m.bottom_restitution << "; values below about 0.8 make the time between bottom "
                                 "collisions too short. Raise physics.bottom_restitution.";
  else if (w.by_kind[0] >= w.by_kind[2])
    d << "Mostly pair collisions: inelastic collapse (model.md M2), restitution epsilon = "
      << m.restitution << ", velocity-dependent e(v) "
      << (m.velocity_dependent_restitution ? "on" : "off — switch it on") << ".";
  else
    d << "Mostly side-wall/lid collisions: grazing contacts with the moving wall.";
  d << " (Limit: engine.storm_events = " << config_.engine.storm_events
    << " per engine.storm_window = " << config_.engine.storm_window << " s.)";
  throw PhysicsError("storm", i, now_, d.str());
}

void Engine::checkParticle(std::uint32_t i, const char* after) const {
  // Cheap checks, every run: NaN and escape through a boundary.
  const Particle& p = state_[i];
  if (!finite(p.v) || !finite(p.r) || !finite(p.w))
    throw PhysicsError("nan", i, now_,
                       "particle " + std::to_string(i) + " has a non-finite position, velocity or "
                       "spin after a " + after + " at t = " + fmt(now_) + " s");
  if (!config_.engine.validate) return;
  const PanPose pose = kin_.pose(now_);
  const double allowed = config_.engine.overlap_tolerance * config_.material.sigma;
  static const char* names[] = {"bottom", "side wall", "lid"};
  for (int b = 0; b < 3; ++b) {
    if (b == 2 && !bounds_.hasLid()) continue;
    const double f = bounds_.gap(static_cast<Boundary>(b), pose, p.r, p.v).f;
    if (f < -allowed)
      throw PhysicsError("escape", i, now_,
                         "particle " + std::to_string(i) + " is " + fmt(-f / config_.material.sigma) +
                             " sigma beyond the " + names[b] + " after a " + after + " at t = " +
                             fmt(now_) + " s");
  }
}

void Engine::validateAll() const {
  const double sigma = config_.material.sigma;
  const double allowed = config_.engine.overlap_tolerance * sigma;
  const double g = config_.material.gravity;
  const PanPose pose = kin_.pose(now_);
  static const char* names[] = {"bottom", "side wall", "lid"};
  std::vector<Vec3> r(state_.size());
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const Particle& p = state_[i];
    r[i] = Ballistic{p.r, p.v, p.t, g}.position(now_);
    if (!finite(r[i]) || !finite(p.v) || !finite(p.w))
      throw PhysicsError("nan", static_cast<long>(i), now_,
                         "particle " + std::to_string(i) + " has a non-finite state at t = " +
                             fmt(now_) + " s");
    for (int b = 0; b < 3; ++b) {
      if (b == 2 && !bounds_.hasLid()) continue;
      const double f = bounds_.gap(static_cast<Boundary>(b), pose, r[i], p.v).f;
      if (f < -allowed)
        throw PhysicsError("escape", static_cast<long>(i), now_,
                           "particle " + std::to_string(i) + " is outside the pan at t = " +
                               fmt(now_) + " s: " + fmt(-f / sigma) + " sigma beyond the " +
                               names[b]);
    }
  }
  // Overlaps, through the grid (itself checked: a particle outside its cell
  // by more than round-off would hide pairs).
  for (std::uint32_t i = 0; i < state_.size(); ++i) {
    if (cell_.empty()) break;
    const std::int16_t* c = &cell_xyz_[3 * i];
    for (int a = 0; a < 3; ++a) {
      const double lo = grid_.origin[a] + c[a] * grid_.size[a];
      const double hi = (a == 2 && grid_.open_top && c[a] == grid_.dims[2] - 1) ? kInf : lo + grid_.size[a];
      const double slack = 1e-9 * sigma;
      if (r[i][a] < lo - slack || r[i][a] > hi + slack)
        throw PhysicsError("grid", i, now_,
                           "particle " + std::to_string(i) + " is outside its cell at t = " +
                               fmt(now_) + " s (engine bug: a missed cell crossing)");
    }
    for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, grid_.dims[2] - 1); ++z)
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, grid_.dims[1] - 1); ++y)
        for (int x = std::max(c[0] - 1, 0); x <= std::min(c[0] + 1, grid_.dims[0] - 1); ++x)
          for (std::int32_t j = head_[grid_.index(x, y, z)]; j >= 0; j = next_[j]) {
            if (static_cast<std::uint32_t>(j) <= i) continue;
            const double d = (r[i] - r[j]).norm();
            if (d < sigma - allowed)
              throw PhysicsError("overlap", i, now_,
                                 "particles " + std::to_string(i) + " and " + std::to_string(j) +
                                     " overlap by " + fmt((sigma - d) / sigma) + " sigma at t = " +
                                     fmt(now_) + " s");
          }
  }
}

Frame Engine::takeFrame() {
  Frame f;
  f.time = now_;
  f.drive_time = kin_.driveTime(now_);
  f.pan_phase = kin_.phase(now_);
  const std::size_t n = state_.size();
  f.position.resize(n);
  f.velocity.resize(n);
  f.spin.resize(n);
  const double g = config_.material.gravity;
  for (std::size_t i = 0; i < n; ++i) {
    const Particle& p = state_[i];
    const Ballistic flight{p.r, p.v, p.t, g};
    f.position[i] = flight.position(now_);
    f.velocity[i] = flight.velocity(now_);
    f.spin[i] = p.w;
  }
  f.counts = counts_;
  f.bottom_hits = std::move(hits_);
  hits_.clear();
  if (config_.engine.validate) validateAll();
  return f;
}

}  // namespace panflow::sim
