// The event-driven engine (model.md M3): Lubachevsky's algorithm with one
// pending event per particle, lazily advanced particles, neighbour lists with
// a shell (built from a fixed lab-frame grid of shell centres), and the moving
// pan's boundaries, searched only by the particles whose shell can reach them.
// It hands out frames (plain arrays) and knows nothing of files or pictures.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "panflow/sim/boundary.hpp"
#include "panflow/sim/cell_grid.hpp"
#include "panflow/sim/collisions.hpp"
#include "panflow/sim/event_queue.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/kinematics.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::sim {

// The neighbour lists' index type: chosen from the particle count, or 32-bit
// whatever the count (for tests of the wide lists on small beds: the
// trajectories are the same either way).
enum class NeighbourIndices { Automatic, Wide };

class Engine {
 public:
  // The state is at time `start_time`; the drive starts at config.pan.drive_start.
  Engine(const SimConfig& config, const ParticleState& initial, double start_time = 0,
         NeighbourIndices indices = NeighbourIndices::Automatic);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  // Processes every event up to time t (inclusive) and stops at t.
  void advanceTo(double t);
  // Positions, velocities and spins at the current time, the event counts,
  // and the bottom collisions recorded since the last frame.
  Frame takeFrame();
  double time() const { return now_; }
  std::size_t size() const { return state_.size(); }
  const EventCounts& counts() const { return counts_; }
  const PanKinematics& kinematics() const { return kin_; }
  const CellGrid& grid() const { return grid_; }
  // Full invariant check (overlaps, containment, NaN, shells and neighbour
  // lists); throws PhysicsError with a diagnosis. Run after every frame in
  // validation mode.
  void validateAll() const;
  // Number of boundary-root iterations so far (cost diagnostics).
  std::uint64_t rootIterations() const { return root_iterations_; }
  // Whether the neighbour lists hold 32-bit indices: for more particles than
  // 16 bits can name, or when built with NeighbourIndices::Wide.
  static bool needsWideIndices(std::size_t particles) { return particles > 65535; }
  bool wideNeighbourIndices() const { return wide_; }

 private:
  // What the prediction's pair loop reads of each neighbour (r, v at local
  // time t) in one 64-byte cache line; the spin, read only at collisions,
  // is kept apart (spin_), and the TC model's last-collision time fills
  // the line.
  struct alignas(64) Particle {
    Vec3 r;
    double t;
    Vec3 v;
    double last_collision;  // TC model
  };
  // A particle's pending event; its time is kept by the queue alone. A pair
  // event holds the other particle (>= 0), any other kind k holds ~k (< 0):
  // 8 bytes instead of 12 with a kind of its own.
  struct Event {
    std::int32_t partner_or_kind;
    std::uint32_t partner_count;  // pair: the partner's collision count when predicted
    static Event of(EventKind kind, std::int32_t partner, std::uint32_t partner_count) {
      return {kind == EventKind::Pair ? partner : ~static_cast<std::int32_t>(kind), partner_count};
    }
    EventKind kind() const {
      return partner_or_kind >= 0 ? EventKind::Pair : static_cast<EventKind>(~partner_or_kind);
    }
  };

  void buildCells();
  void advanceParticle(std::uint32_t i, double t);
  void predict(std::uint32_t i);
  void predictAll();
  double shellExitTime(std::uint32_t i) const;
  void processEvent(std::uint32_t i);
  void collidePair(std::uint32_t i, std::uint32_t j);
  void collideBoundary(std::uint32_t i, Boundary b);
  void rebuildShell(std::uint32_t i);
  void addNeighbour(std::uint32_t i, std::uint32_t j);
  // The same on lists of a known index type (a rebuild chooses the type once).
  template <class Index>
  void rebuildShellIn(Index* lists, std::uint32_t i);
  template <class Index>
  void addNeighbourIn(Index* lists, std::uint32_t i, std::uint32_t j);
  template <class Index>
  void removeNeighbourIn(Index* lists, std::uint32_t i, std::uint32_t j);
  void setShell(std::uint32_t i);
  bool mayTouch(const Vec3& centre_a, const Vec3& centre_b) const;
  // previous_collision: particle i's collision before this one (-inf if none).
  // Inlined: a call costs (b) about 1 % in instructions.
  [[gnu::always_inline]] inline void noteCollision(std::uint32_t i, EventKind kind,
                                                   double previous_collision);
  [[noreturn, gnu::noinline]] void reportStorm(std::uint32_t i) const;
  void checkParticle(std::uint32_t i, const char* after) const;
  [[gnu::noinline]] void checkParticleFully(std::uint32_t i, const char* after) const;
  void startDrive();
  const PanPose& poseNow();
  int cellOf(std::uint32_t i, const Vec3& r) const;
  void cellInsert(std::uint32_t i, int cell);
  void cellRemove(std::uint32_t i, int cell);
  template <class Visit>
  void forEachInNeighbourCells(int cell, Visit&& visit) const;
  // Calls use(list) with a pointer to particle i's neighbour slots, of
  // whichever index type the engine holds.
  template <class Use>
  decltype(auto) withList(std::uint32_t i, Use&& use) const {
    const std::size_t at = std::size_t(i) * capacity_;
    return wide_ ? use(neighbours32_.data() + at) : use(neighbours16_.data() + at);
  }

  SimConfig config_;
  PanKinematics kin_;
  Boundaries bounds_;
  CollisionRules rules_;
  CellGrid grid_;
  double now_;
  double horizon_;
  bool drive_on_;
  double shell_radius_;         // delta: how far a particle may move from its shell centre
  double neighbour_distance2_;  // (sigma + 2 delta)^2 between shell centres
  std::uint32_t capacity_;      // neighbours stored per particle

  std::vector<Particle> state_;
  std::vector<Vec3> spin_;  // at every time (no flight changes it)
  std::vector<Event> events_;
  std::vector<std::uint32_t> count_;  // collisions of each particle (stale detection)
  // Shells: centre, the boundaries the shell can reach (bit b for Boundary b),
  // and the symmetric neighbour lists (capacity_ slots per particle; a count
  // of kOverflow means the list is incomplete and the grid cells are searched).
  std::vector<Vec3> shell_centre_;
  std::vector<std::uint8_t> near_;
  // The slots hold 16-bit indices when every particle index fits (most
  // scenes: half the bytes), 32-bit ones otherwise; the other vector is empty.
  bool wide_;
  std::vector<std::uint16_t> neighbours16_;
  std::vector<std::uint32_t> neighbours32_;
  std::vector<std::uint8_t> neighbour_count_;
  static constexpr std::uint8_t kOverflow = 255;
  // Grid of shell centres (singly linked lists per cell, newest first),
  // changed only at rebuilds: leaving a cell walks its short list instead of
  // keeping a back link (4 bytes a particle). The cell of each particle is
  // kept: finding it again from the shell centre cost 0.8 % of case (a)'s
  // instructions (docs/benchmarks.md).
  std::vector<std::int32_t> cell_, next_, head_;
  int shellCell(std::uint32_t i) const { return cell_[i]; }
  // The calendar queue, called directly (no virtual call per event); the
  // reference queue replaces it when config.engine.reference_queue is set.
  CalendarQueue calendar_;
  std::unique_ptr<ReferenceQueue> reference_;
  void queueReset(const std::vector<double>& times) {
    reference_ ? reference_->reset(times) : calendar_.reset(times);
  }
  void queueUpdate(std::uint32_t i, double time) {
    reference_ ? reference_->update(i, time) : calendar_.update(i, time);
  }
  std::uint32_t queueTop() { return reference_ ? reference_->top() : calendar_.top(); }
  double queueTopTime() { return reference_ ? reference_->topTime() : calendar_.topTime(); }

  // Event-storm detection (always on), 8 bytes a particle in one word: the
  // window's start in bits 34-46, the total in bits 47-63, pair collisions in
  // bits 0-16, bottom ones in 17-33, the wall and lid ones the rest.
  // The start is kept in ticks of storm_window / 2048 since the engine's
  // start, modulo 2^13: the particle's previous collision (the TC model's
  // last-collision time) is at most one window after the window's start, so
  // when the previous collision lies within a window of now the true
  // distance in ticks is under 4097 and the modulus is exact; when it lies
  // further back the window has ended anyway. A window thus keeps every
  // collision within storm_window of its first, and none later than
  // storm_window * (1 + 1 / 2048). A run stops once the total exceeds
  // storm_events, so no count passes storm_events + 1, which kMaxStormEvents
  // keeps within 17 bits.
  struct StormWindow {
    std::uint64_t word = 0;
    static constexpr int kStartShift = 34, kTotalShift = 47, kFieldBits = 17;
    static constexpr std::uint64_t kField = (std::uint64_t(1) << kFieldBits) - 1;
    static constexpr std::uint64_t kStartMask = (std::uint64_t(1) << 13) - 1;
    static constexpr double kTicksPerWindow = 2048;
    std::uint32_t events() const { return static_cast<std::uint32_t>(word >> kTotalShift); }
    std::uint32_t pair() const { return static_cast<std::uint32_t>(word & kField); }
    std::uint32_t bottom() const {
      return static_cast<std::uint32_t>((word >> kFieldBits) & kField);
    }
    std::uint32_t wallOrLid() const { return events() - pair() - bottom(); }
    std::uint64_t startTick() const { return (word >> kStartShift) & kStartMask; }
  };
  // Ticks of the storm window since the engine's start (not below 0: time
  // never goes back), saturated far beyond any run's length.
  std::uint64_t stormTick() const {
    const double ticks = (now_ - storm_origin_) * storm_ticks_per_second_;
    // (through int64: x86-64 has no direct conversion to unsigned)
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::min(ticks, 0x1p62)));
  }
  double storm_origin_ = 0;
  double storm_ticks_per_second_ = 0;

 public:
  static constexpr long kMaxStormEvents = EngineOptions::kMaxStormEvents;

 private:
  std::vector<StormWindow> storm_;

  PanPose pose_now_;
  double pose_time_ = -1e300;
  EventCounts counts_;
  std::vector<BottomHit> hits_;
  std::uint64_t root_iterations_ = 0;
};

}  // namespace panflow::sim
