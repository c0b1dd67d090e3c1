#include "panflow/sim/engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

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

bool finite(const Vec3& x) {
  return std::isfinite(x.x()) && std::isfinite(x.y()) && std::isfinite(x.z());
}
}  // namespace

// ------------------------------------------------------------------- engine

Engine::Engine(const SimConfig& config, const ParticleState& initial, double start_time,
               NeighbourIndices indices)
    : config_(config),
      kin_(config.pan),
      bounds_(kin_, config.material, config.approximations,
              config.engine.root_tolerance * config.material.sigma),
      rules_(CollisionRules::fromParams(config.material)),
      grid_(CellGrid::forPan(config.pan, config.material,
                             std::max(config.engine.cell_factor, config.engine.neighbour_shell))),
      now_(start_time),
      drive_on_(false),
      shell_radius_(0.5 * (config.engine.neighbour_shell - 1) * config.material.sigma),
      neighbour_distance2_(std::pow(config.engine.neighbour_shell * config.material.sigma, 2)),
      capacity_(static_cast<std::uint32_t>(
          std::clamp<long>(config.engine.neighbour_capacity, 1, kOverflow - 1))),
      wide_(indices == NeighbourIndices::Wide || needsWideIndices(initial.position.size())) {
  const std::size_t n = initial.position.size();
  if (n == 0) throw Error("engine: no particles");
  if (!(config.engine.neighbour_shell > 1))
    throw Error("engine: neighbour_shell = " + fmt(config.engine.neighbour_shell) +
                " must be greater than 1 (neighbour distance / sigma)");
  if (!(config.engine.storm_window > 0))
    throw Error("engine: storm_window = " + fmt(config.engine.storm_window) +
                " s must be greater than 0");
  if (config.engine.storm_events > kMaxStormEvents)
    throw Error("engine: storm_events = " + std::to_string(config.engine.storm_events) +
                " must be at most " + std::to_string(kMaxStormEvents));
  if (initial.velocity.size() != n || initial.spin.size() != n)
    throw Error("engine: initial state arrays differ in length");
  horizon_ = std::isfinite(kin_.period()) ? config.engine.horizon_fraction * kin_.period() : 1.0;
  state_.resize(n);
  spin_.resize(n);
  // Smooth spheres (MaterialParams::spin false) carry no spin: a snapshot from
  // a rough run must not bring stale spins along.
  const bool spin = config.material.spin;
  for (std::size_t i = 0; i < n; ++i) {
    state_[i] = {initial.position[i], now_, initial.velocity[i], -kInf};
    spin_[i] = spin ? initial.spin[i] : Vec3(Vec3::Zero());
  }
  events_.assign(n, Event::of(EventKind::Recheck, -1, 0));
  count_.assign(n, 0);
  storm_.assign(n, StormWindow{});
  storm_origin_ = now_;
  // (finite for any window: ticks of a window too short for double times
  // saturate, leaving the test on the previous collision)
  storm_ticks_per_second_ =
      std::min(StormWindow::kTicksPerWindow / config.engine.storm_window, 1e300);
  if (config.engine.reference_queue) reference_ = std::make_unique<ReferenceQueue>();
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
  cell_.assign(n, -1);
  shell_centre_.assign(n, Vec3::Zero());
  near_.assign(n, 0);
  neighbours16_.assign(wide_ ? 0 : n * capacity_, 0);
  neighbours32_.assign(wide_ ? n * capacity_ : 0, 0);
  neighbour_count_.assign(n, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!finite(state_[i].r) || !finite(state_[i].v) || !finite(spin_[i]))
      throw PhysicsError(FailureKind::Nan, i, now_,
                         "particle " + std::to_string(i) +
                             " has a non-finite initial position, "
                             "velocity or spin");
    cellInsert(i, cellOf(i, state_[i].r));
    setShell(i);
  }
  for (std::uint32_t i = 0; i < n; ++i)
    forEachInNeighbourCells(shellCell(i), [&](std::uint32_t j) {
      if (j > i && mayTouch(shell_centre_[i], shell_centre_[j])) {
        addNeighbour(i, j);
        addNeighbour(j, i);
      }
    });
}

int Engine::cellOf(std::uint32_t i, const Vec3& r) const {
  int c[3];
  if (!grid_.locate(r, c))
    throw PhysicsError(FailureKind::Escape, i, now_,
                       "particle " + std::to_string(i) + " escaped the pan by t = " + fmt(now_) +
                           " s: it is at (" + fmt(r.x()) + ", " + fmt(r.y()) + ", " + fmt(r.z()) +
                           ") m, which no particle inside the pan can reach");
  return grid_.index(c[0], c[1], c[2]);
}

template <class Visit>
void Engine::forEachInNeighbourCells(int cell, Visit&& visit) const {
  grid_.forEachNeighbourCell(cell, [&](int c) {
    for (std::int32_t j = head_[c]; j >= 0; j = next_[j]) visit(static_cast<std::uint32_t>(j));
  });
}

bool Engine::mayTouch(const Vec3& a, const Vec3& b) const {
  // Two centres, each within delta of its shell centre, come within sigma only
  // if the shell centres are closer than sigma + 2 delta.
  return (a - b).squaredNorm() < neighbour_distance2_;
}

void Engine::setShell(std::uint32_t i) {
  shell_centre_[i] = state_[i].r;
  std::uint8_t mask = 0;
  for (int b = 0; b < 3; ++b)
    if (bounds_.mayReach(static_cast<Boundary>(b), state_[i].r, shell_radius_)) mask |= 1u << b;
  near_[i] = mask;
}

void Engine::addNeighbour(std::uint32_t i, std::uint32_t j) {
  wide_ ? addNeighbourIn(neighbours32_.data(), i, j) : addNeighbourIn(neighbours16_.data(), i, j);
}

template <class Index>
void Engine::addNeighbourIn(Index* lists, std::uint32_t i, std::uint32_t j) {
  std::uint8_t& k = neighbour_count_[i];
  if (k == kOverflow) return;
  if (k == capacity_) {
    k = kOverflow;  // incomplete from now on: predictions search the cells
    return;
  }
  lists[std::size_t(i) * capacity_ + k++] = static_cast<Index>(j);
}

template <class Index>
void Engine::removeNeighbourIn(Index* lists, std::uint32_t i, std::uint32_t j) {
  std::uint8_t& k = neighbour_count_[i];
  if (k == kOverflow) return;
  Index* list = lists + std::size_t(i) * capacity_;
  for (std::uint32_t a = 0; a < k; ++a)
    if (list[a] == j) {
      list[a] = list[--k];
      return;
    }
}

void Engine::cellInsert(std::uint32_t i, int cell) {
  cell_[i] = cell;
  next_[i] = head_[cell];
  head_[cell] = static_cast<std::int32_t>(i);
}

void Engine::cellRemove(std::uint32_t i, int cell) {
  // The lists hold a particle or two (cells of about 1.5 sigma): a walk
  // costs less than the 4 bytes a particle of a back link.
  std::int32_t* link = &head_[cell];
  while (*link != static_cast<std::int32_t>(i)) link = &next_[*link];
  *link = next_[i];
}

const PanPose& Engine::poseNow() {
  if (pose_time_ != now_) {
    // The resting pan's pose is the same at every time but for its time stamp
    // (M1): no trigonometry while it rests.
    const bool rests = !(kin_.driveTime(now_) >= 0 && kin_.omega() > 0);
    if (pose_time_ > -1e300 && !pose_now_.moving && rests)
      pose_now_.time = now_;
    else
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
  if (g != 0) {  // with g = 0 both terms are +0: skipping them changes no bit
    p.r.z() -= 0.5 * g * dt * dt;
    p.v.z() -= g * dt;
  }
  p.t = t;
}

// Contact time of a pair, or infinity if none comes before `before`
// (inlined into the prediction's loop over candidates). Without gravity
// (kGravity false, g = 0) the terms in g are left out: they add +0, so the
// result is the same to the bit.
template <bool kGravity>
struct PairClock {
  Vec3 ri, vi;  // the predicted particle, at now
  double now, g, sigma2;
  template <class P>
  double contactTime(const P& pj, double before) const {
    // Gravity cancels in the relative motion (M3): a quadratic in time.
    const double dtj = now - pj.t;
    Vec3 dr = ri - pj.r - pj.v * dtj;
    Vec3 dv = vi - pj.v;
    if constexpr (kGravity) {
      dr.z() += 0.5 * g * dtj * dtj;
      dv.z() += g * dtj;
    }
    const double b = dr.dot(dv);
    const double c = dr.squaredNorm() - sigma2;
    // A pair that recedes (b >= 0), or that cannot meet before `before`
    // (the root c / (-b + sqrt(b^2 - a c)) is at least c / (-2 b)), needs no
    // square root. The two tests are combined without branching: about half
    // the candidates fail the first and most of the rest the second, so a
    // branch on each was mispredicted often; the one branch left is taken by
    // about one candidate in eight.
    const bool recedes = b >= 0;
    const bool too_late = !(c <= 0) & (c >= -2 * b * (before - now));
    if (recedes | too_late) return kInf;
    if (c <= 0) return now;  // touching or overlapping by round-off, approaching
    const double a = dv.squaredNorm();
    const double disc = b * b - a * c;
    if (disc <= 0) return kInf;
    return now + c / (-b + std::sqrt(disc));
  }
};

double Engine::shellExitTime(std::uint32_t i) const {
  // The flight leaves the ball |r - c| <= delta no earlier than the straight
  // line d(s) = r + v s leaves the ball of radius delta - e, provided gravity
  // moves it by less than e (g s^2 / 2 <= e): |r(s) - c| <= |d(s) - c| + g s^2 / 2.
  const Particle& p = state_[i];  // already at now_
  const Vec3 d = p.r - shell_centre_[i];
  const double d2 = d.squaredNorm(), b = d.dot(p.v), v2 = p.v.squaredNorm();
  const double g = config_.material.gravity;
  // Time at which |d + v s| = radius (d inside it): the positive root.
  auto lineExit = [&](double radius) {
    const double c = d2 - radius * radius;  // < 0
    if (v2 == 0) return kInf;
    const double disc = b * b - v2 * c;
    // The stable form for either sign of b, picked by an index rather than a
    // branch: b's sign is a coin toss after a collision (and the compiler
    // turns a conditional expression back into a branch).
    const double root = std::sqrt(disc);
    const double numerator[2] = {root - b, -c}, denominator[2] = {v2, b + root};
    const int outward = b > 0;
    return numerator[outward] / denominator[outward];
  };
  const double room = shell_radius_ - std::sqrt(d2);
  if (room <= 0) return now_;
  if (g == 0) return now_ + lineExit(shell_radius_);
  // Leave gravity a share e of the room: what it takes over the gravity-free
  // exit time, at most half the room.
  const double s0 = lineExit(shell_radius_);
  const double e = std::min(0.5 * g * s0 * s0, 0.5 * room);
  return now_ + std::min(lineExit(shell_radius_ - e), std::sqrt(2 * e / g));
}

void Engine::predict(std::uint32_t i) {
  advanceParticle(i, now_);
  const Particle& p = state_[i];
  const std::uint8_t near = near_[i];
  // Boundary searches end at the horizon (a recheck); a particle whose shell
  // reaches no boundary needs none. Root searches never cross the drive start
  // (the gap functions change there).
  double limit = near ? now_ + horizon_ : kInf;
  if (!drive_on_) limit = std::min(limit, std::max(config_.pan.drive_start, now_));
  struct Candidate {
    double time;
    std::int32_t partner;
    std::uint32_t partner_count;
    EventKind kind;
  } best{limit, -1, 0, EventKind::Recheck};
  const double exit = shellExitTime(i);
  if (exit < best.time) best = {exit, -1, 0, EventKind::Rebuild};

  // Pairs: the neighbour list; the cells around an overflowing list; or
  // everybody when testing the lists.
  const double sigma = config_.material.sigma, g = config_.material.gravity;
  auto searchPairs = [&](auto gravity, const auto* lists) {
    const PairClock<decltype(gravity)::value> clock{p.r, p.v, now_, g, sigma * sigma};
    // The earliest contact so far is kept by selects, not a branch: which
    // candidate is earliest is not predictable. The partner's collision
    // count is read once at the end (no count changes during a prediction).
    double best_time = best.time;
    std::int32_t best_partner = -1;
    auto consider = [&](std::uint32_t j) {
      const double t = clock.contactTime(state_[j], best_time);
      // All ones when t is earlier (written as a mask: the compiler turns
      // a conditional assignment back into a branch).
      const std::int32_t earlier = -static_cast<std::int32_t>(t < best_time);
      best_partner ^= (best_partner ^ static_cast<std::int32_t>(j)) & earlier;
      best_time = std::min(best_time, t);  // t < best_time ? t : best_time
    };
    if (config_.engine.all_pairs) {
      for (std::uint32_t j = 0; j < state_.size(); ++j)
        if (j != i) consider(j);
    } else if (neighbour_count_[i] == kOverflow) {
      forEachInNeighbourCells(shellCell(i), [&](std::uint32_t j) {
        if (j != i) consider(j);
      });
    } else {
      const auto* list = lists + std::size_t(i) * capacity_;
      for (std::uint32_t k = 0, n = neighbour_count_[i]; k < n; ++k) consider(list[k]);
    }
    if (best_partner >= 0) best = {best_time, best_partner, count_[best_partner], EventKind::Pair};
  };
  // One instance per gravity and index type: the loop over the list is the
  // engine's hottest, and a choice inside it costs about 3 % of case (a).
  if (g == 0)
    wide_ ? searchPairs(std::false_type{}, neighbours32_.data())
          : searchPairs(std::false_type{}, neighbours16_.data());
  else
    wide_ ? searchPairs(std::true_type{}, neighbours32_.data())
          : searchPairs(std::true_type{}, neighbours16_.data());

  // Moving boundaries the shell can reach, searched only up to the best event so far (M3).
  if (near) {
    const Ballistic flight{p.r, p.v, now_, config_.material.gravity};
    const FlightStart start = bounds_.start(flight, poseNow());
    static constexpr Boundary kBoundaries[] = {Boundary::Bottom, Boundary::Wall, Boundary::Lid};
    static constexpr EventKind kKinds[] = {EventKind::Bottom, EventKind::Wall, EventKind::Lid};
    for (int k = 0; k < 3; ++k) {
      if (!(near & (1u << k))) continue;
      const RootResult r = bounds_.firstContact(kBoundaries[k], flight, best.time, start);
      root_iterations_ += r.iterations;
      if (r.contact)
        best = {r.time, -1, 0, kKinds[k]};
      else if (r.time < best.time)
        best = {r.time, -1, 0, EventKind::Recheck};  // search gave up: look again there
    }
  }

  events_[i] = Event::of(best.kind, best.partner, best.partner_count);
  queueUpdate(i, best.time);
}

void Engine::predictAll() {
  std::vector<double> times(state_.size(), kInf);
  queueReset(times);
  for (std::uint32_t i = 0; i < state_.size(); ++i) predict(i);
}

void Engine::startDrive() {
  drive_on_ = true;
  pose_time_ = -1e300;
  predictAll();
}

void Engine::advanceTo(double t) {
  if (t < now_)
    throw Error("engine: advanceTo(" + fmt(t) + ") is before the current time " + fmt(now_));
  for (;;) {
    if (!drive_on_ && config_.pan.drive_start <= t && queueTopTime() >= config_.pan.drive_start) {
      now_ = config_.pan.drive_start;
      startDrive();
      continue;
    }
    const std::uint32_t i = queueTop();
    const double te = queueTopTime();
    if (te > t) break;
    if (te < now_) {
      // Time must never go backwards: an event predicted in the past is a bug
      // in a prediction, not something to paper over.
      if (te < now_ - 1e-12 * std::max(1.0, std::abs(now_)))
        throw PhysicsError(FailureKind::Time, i, now_,
                           std::string("time went backwards: ") + eventKindName(events_[i].kind()) +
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
  switch (ev.kind()) {
    case EventKind::Pair: {
      const auto j = static_cast<std::uint32_t>(ev.partner_or_kind);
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
    case EventKind::Rebuild:
      rebuildShell(i);
      return;
    case EventKind::Recheck:
    default:
      ++counts_.by_kind[static_cast<int>(EventKind::Recheck)];
      predict(i);
      return;
  }
}

// The per-collision checks, inline; what they find is reported out of line.
void Engine::noteCollision(std::uint32_t i, EventKind kind, double previous_collision) {
  StormWindow& w = storm_[i];
  const double window = config_.engine.storm_window;
  const std::uint64_t tick = stormTick();
  // The window has ended if the previous collision is more than a window ago
  // (then the start is too), or else if the start is more than a window of
  // ticks ago (the difference modulo 2^13 is exact then: StormWindow).
  const bool ended = (now_ - previous_collision > window) |
                     (((tick - w.startTick()) & StormWindow::kStartMask) >
                      static_cast<std::uint64_t>(StormWindow::kTicksPerWindow));
  if (ended) w.word = (tick & StormWindow::kStartMask) << StormWindow::kStartShift;
  constexpr std::uint64_t kOne = std::uint64_t(1) << StormWindow::kTotalShift;
  w.word += kind == EventKind::Pair     ? kOne + 1
            : kind == EventKind::Bottom ? kOne + (std::uint64_t(1) << StormWindow::kFieldBits)
                                        : kOne;
  if (w.events() > static_cast<std::uint32_t>(config_.engine.storm_events)) reportStorm(i);
}

void Engine::checkParticle(std::uint32_t i, const char* after) const {
  // Cheap checks, every run: NaN and escape through a boundary. One test for
  // the common case: x * 0 is 0 for every finite x, NaN for infinities and
  // NaN (the sum only overflows for absurd finite values, which the exact
  // test then clears).
  const Particle& p = state_[i];
  const double any = (p.r.sum() + p.v.sum() + spin_[i].sum()) * 0.0;
  if (any != 0.0 || config_.engine.validate) checkParticleFully(i, after);
}

void Engine::collidePair(std::uint32_t i, std::uint32_t j) {
  advanceParticle(i, now_);
  advanceParticle(j, now_);
  Particle& a = state_[i];
  Particle& b = state_[j];
  const Vec3 n = (a.r - b.r).normalized();
  PairState s{a.v, spin_[i], b.v, spin_[j]};
  const double tc = config_.material.tc_time;
  const double previous_i = a.last_collision, previous_j = b.last_collision;
  const bool elastic = tc > 0 && (now_ - previous_i < tc || now_ - previous_j < tc);
  a.last_collision = b.last_collision = now_;
  counts_.tc_elastic += elastic;
  if (elastic ? rules_.elasticPair(n, s) : rules_.pair(n, s)) {
    a.v = s.v1, spin_[i] = s.w1, b.v = s.v2, spin_[j] = s.w2;
  }
  ++counts_.by_kind[static_cast<int>(EventKind::Pair)];
  ++count_[i];
  ++count_[j];
  noteCollision(i, EventKind::Pair, previous_i);
  noteCollision(j, EventKind::Pair, previous_j);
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
  const double previous = p.last_collision;
  const bool elastic = tc > 0 && now_ - previous < tc;
  p.last_collision = now_;
  counts_.tc_elastic += elastic;
  const Vec3 before = p.v;
  if (b == Boundary::Bottom)
    rules_.bottomRule(n, wall_velocity, p.v, elastic);  // M2.3
  else if (elastic)
    rules_.elasticWall(n, wall_velocity, p.v);
  else
    rules_.wall(n, wall_velocity, p.v, spin_[i]);  // M2.2
  if (elastic) {
    // The TC lift speed: an elastic bounce leaves at least this fast (also
    // when round-off made the rule see no approach where the gap saw one). On
    // the side wall and the lid it matters only with physics.wall_restitution
    // < 1: gravity presses a particle against the tilted wall, and the pan's
    // motion against the lid, and it collapses there as on the bottom.
    const double lift = config_.material.tc_lift_speed;
    const double away = (p.v - wall_velocity).dot(n);
    if (away < lift) p.v += (lift - away) * n;
  }
  if (b == Boundary::Bottom) {
    kind = EventKind::Bottom;
    if (config_.engine.record_bottom_hits) {
      const Vec3 at = kin_.toPan(pose, contact);
      hits_.push_back({now_, at.x(), at.y(), config_.material.mass * (p.v - before).dot(n)});
    }
  } else {
    kind = b == Boundary::Wall ? EventKind::Wall : EventKind::Lid;
  }
  ++counts_.by_kind[static_cast<int>(kind)];
  ++count_[i];
  noteCollision(i, kind, previous);
  checkParticle(i, eventKindName(kind));
  predict(i);
}

void Engine::rebuildShell(std::uint32_t i) {
  wide_ ? rebuildShellIn(neighbours32_.data(), i) : rebuildShellIn(neighbours16_.data(), i);
}

template <class Index>
void Engine::rebuildShellIn(Index* lists, std::uint32_t i) {
  advanceParticle(i, now_);
  const int old_cell = shellCell(i);
  // Leave the old neighbours' lists (all of them are within reach of the old
  // cell when this list overflowed).
  if (neighbour_count_[i] == kOverflow) {
    forEachInNeighbourCells(old_cell, [&](std::uint32_t j) {
      if (j != i) removeNeighbourIn(lists, j, i);
    });
  } else {
    const Index* list = lists + std::size_t(i) * capacity_;
    for (std::uint32_t k = 0, n = neighbour_count_[i]; k < n; ++k)
      removeNeighbourIn(lists, list[k], i);
  }
  neighbour_count_[i] = 0;
  const int cell = cellOf(i, state_[i].r);
  if (cell != old_cell) {
    cellRemove(i, old_cell);
    cellInsert(i, cell);
  }
  setShell(i);
  const Vec3 c = shell_centre_[i];
  // The neighbours are gathered first and added after: about one centre in
  // five is a neighbour, so a branch on each was mispredicted often; the
  // gathering is branch-free (the slot is written always, kept or not). The
  // same neighbours are added in the same order.
  constexpr std::uint32_t kGathered = 64;
  std::uint32_t gathered[kGathered];
  std::uint32_t count = 0;
  auto addGathered = [&] {
    for (std::uint32_t k = 0; k < count; ++k) {
      addNeighbourIn(lists, i, gathered[k]);
      addNeighbourIn(lists, gathered[k], i);
    }
    count = 0;
  };
  const Vec3* centres = shell_centre_.data();
  const std::int32_t* head = head_.data();
  const std::int32_t* next = next_.data();
  // Only the cells the neighbour distance reaches from c (about 20 of the 27):
  // the same neighbours, in the same order.
  grid_.forEachNeighbourCellWithin(cell, c, std::sqrt(neighbour_distance2_),
                                   1e-9 * config_.material.sigma, [&](int cj) {
                                     for (std::int32_t j = head[cj]; j >= 0; j = next[j]) {
                                       const auto uj = static_cast<std::uint32_t>(j);
                                       gathered[count] = uj;
                                       count += (uj != i) & mayTouch(c, centres[uj]);
                                       if (count == kGathered) addGathered();
                                     }
                                   });
  addGathered();
  ++counts_.by_kind[static_cast<int>(EventKind::Rebuild)];
  predict(i);
}

void Engine::reportStorm(std::uint32_t i) const {
  const StormWindow& w = storm_[i];
  // A particle colliding this often is in inelastic collapse or stuck in
  // round-off at the bottom (model.md M2, M2.3): stop with a diagnosis.
  const auto& m = config_.material;
  std::ostringstream d;
  const std::uint32_t by_kind[3] = {w.pair(), w.bottom(), w.wallOrLid()};
  // The window's span to a tick (storm_window / 2048); an endless window
  // has no ticks and began with the run.
  const double window_span =
      storm_ticks_per_second_ > 0
          ? static_cast<double>((stormTick() - w.startTick()) & StormWindow::kStartMask) /
                storm_ticks_per_second_
          : now_ - storm_origin_;
  d << "event storm: particle " << i << " took part in " << w.events() << " collisions within "
    << fmt(window_span) << " s up to t = " << fmt(now_) << " s (" << by_kind[0] << " pair, "
    << by_kind[1] << " bottom, " << by_kind[2] << " wall/lid). ";
  if (by_kind[1] >= by_kind[0] && by_kind[1] >= by_kind[2]) {
    d << "Mostly bottom collisions: round-off at the bottom (model.md M2.3), bottom restitution "
         "epsilon_b = "
      << m.bottom_restitution;
    if (m.bottom_restitution < 0.8)
      d << "; values below about 0.8 make the time between bottom collisions too short. Raise "
           "physics.bottom_restitution.";
    else if (m.tc_time == 0)
      d << " (not the cause); the TC model is off (physics.tc_time = 0), and it is what ends a "
           "particle's ever faster bouncing on the moving bottom: set physics.tc_time (default "
           "2e-6 s).";
    else
      d << ".";
  } else if (by_kind[0] >= by_kind[2])
    d << "Mostly pair collisions: inelastic collapse (model.md M2), restitution epsilon = "
      << m.restitution << ", velocity-dependent e(v) "
      << (m.velocity_dependent_restitution ? "on" : "off — switch it on") << ".";
  else if (m.wall_restitution < 1 && (m.tc_time == 0 || m.tc_lift_speed == 0))
    d << "Mostly side-wall/lid collisions: inelastic collapse against the wall or lid, "
         "physics.wall_restitution = "
      << m.wall_restitution << " with "
      << (m.tc_time == 0 ? "the TC model off (physics.tc_time = 0)"
                         : "the TC lift speed off (physics.tc_lift_speed = 0)")
      << ": set it, or physics.wall_restitution = 1.";
  else
    d << "Mostly side-wall/lid collisions: grazing contacts with the moving wall"
      << (m.wall_restitution < 1 ? " (physics.wall_restitution = " + fmt(m.wall_restitution) +
                                       " < 1: a particle pressed against the wall also "
                                       "collapses there; try 1)"
                                 : std::string())
      << ".";
  d << " (Limit: engine.storm_events = " << config_.engine.storm_events
    << " per engine.storm_window = " << config_.engine.storm_window << " s.)";
  throw PhysicsError(FailureKind::Storm, i, now_, d.str());
}

void Engine::checkParticleFully(std::uint32_t i, const char* after) const {
  const Particle& p = state_[i];
  if (!finite(p.v) || !finite(p.r) || !finite(spin_[i]))
    throw PhysicsError(FailureKind::Nan, i, now_,
                       "particle " + std::to_string(i) +
                           " has a non-finite position, velocity or "
                           "spin after a " +
                           after + " at t = " + fmt(now_) + " s");
  if (!config_.engine.validate) return;
  const PanPose pose = kin_.pose(now_);
  const double allowed = config_.engine.overlap_tolerance * config_.material.sigma;
  static const char* names[] = {"bottom", "side wall", "lid"};
  for (int b = 0; b < 3; ++b) {
    if (b == 2 && !bounds_.hasLid()) continue;
    const double f = bounds_.gap(static_cast<Boundary>(b), pose, p.r, p.v).f;
    if (f < -allowed)
      throw PhysicsError(FailureKind::Escape, i, now_,
                         "particle " + std::to_string(i) + " is " +
                             fmt(-f / config_.material.sigma) + " sigma beyond the " + names[b] +
                             " after a " + after + " at t = " + fmt(now_) + " s");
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
    if (!finite(r[i]) || !finite(p.v) || !finite(spin_[i]))
      throw PhysicsError(
          FailureKind::Nan, static_cast<long>(i), now_,
          "particle " + std::to_string(i) + " has a non-finite state at t = " + fmt(now_) + " s");
    for (int b = 0; b < 3; ++b) {
      if (b == 2 && !bounds_.hasLid()) continue;
      const double f = bounds_.gap(static_cast<Boundary>(b), pose, r[i], p.v).f;
      if (f < -allowed)
        throw PhysicsError(FailureKind::Escape, static_cast<long>(i), now_,
                           "particle " + std::to_string(i) +
                               " is outside the pan at t = " + fmt(now_) +
                               " s: " + fmt(-f / sigma) + " sigma beyond the " + names[b]);
    }
  }
  // Shells: every particle within its shell, filed in the cell of its shell
  // centre; overlaps and the neighbour lists' completeness through the grid.
  const double slack = 1e-9 * sigma;
  for (std::uint32_t i = 0; i < state_.size(); ++i) {
    if ((r[i] - shell_centre_[i]).norm() > shell_radius_ + slack)
      throw PhysicsError(FailureKind::Grid, i, now_,
                         "particle " + std::to_string(i) +
                             " is outside its neighbour shell at t = " + fmt(now_) +
                             " s (engine bug: a missed shell exit)");
  }
  // Each particle is filed once, in the cell of its shell centre.
  std::size_t filed = 0;
  for (int cell = 0; cell < static_cast<int>(head_.size()); ++cell)
    for (std::int32_t j = head_[cell]; j >= 0; j = next_[j], ++filed) {
      int c[3];
      const auto uj = static_cast<std::uint32_t>(j);
      if (filed >= state_.size() || !grid_.locate(shell_centre_[uj], c) ||
          grid_.index(c[0], c[1], c[2]) != cell || cell_[uj] != cell)
        throw PhysicsError(FailureKind::Grid, uj, now_,
                           "particle " + std::to_string(uj) +
                               " is filed in the wrong grid cell at t = " + fmt(now_) +
                               " s (engine bug)");
    }
  if (filed != state_.size())
    throw PhysicsError(FailureKind::Grid, -1, now_,
                       std::to_string(filed) + " of " + std::to_string(state_.size()) +
                           " particles are filed in the grid at t = " + fmt(now_) +
                           " s (engine bug)");
  auto listed = [&](std::uint32_t i, std::uint32_t j) {
    if (neighbour_count_[i] == kOverflow) return true;
    return withList(i, [&](const auto* list) {
      return std::find(list, list + neighbour_count_[i], j) != list + neighbour_count_[i];
    });
  };
  for (std::uint32_t i = 0; i < state_.size(); ++i) {
    forEachInNeighbourCells(shellCell(i), [&](std::uint32_t j) {
      if (j <= i) return;
      const double d = (r[i] - r[j]).norm();
      if (d < sigma - allowed)
        throw PhysicsError(FailureKind::Overlap, i, now_,
                           "particles " + std::to_string(i) + " and " + std::to_string(j) +
                               " overlap by " + fmt((sigma - d) / sigma) +
                               " sigma at t = " + fmt(now_) + " s");
      if (mayTouch(shell_centre_[i], shell_centre_[j]) && !(listed(i, j) && listed(j, i)))
        throw PhysicsError(FailureKind::Grid, i, now_,
                           "particles " + std::to_string(i) + " and " + std::to_string(j) +
                               " are neighbours missing from a neighbour list at t = " + fmt(now_) +
                               " s (engine bug)");
    });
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
    f.spin[i] = spin_[i];
  }
  f.counts = counts_;
  f.bottom_hits = std::move(hits_);
  hits_.clear();
  if (config_.engine.validate) validateAll();
  return f;
}

}  // namespace panflow::sim
