// What the engine hands out: plain arrays at one instant. Renderers, analysis
// and writers see only frames, never the engine (data flows one way).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "panflow/core/types.hpp"

namespace panflow::sim {

// Rebuild: a particle left its neighbour-list shell (event-driven engine) or
// the neighbour lists were rebuilt (DEM).
enum class EventKind : std::uint8_t { Pair, Bottom, Wall, Lid, Rebuild, Recheck, Count };
inline constexpr int kEventKinds = static_cast<int>(EventKind::Count);
inline const char* eventKindName(EventKind k) {
  static const char* names[] = {"pair", "bottom", "wall", "lid", "rebuild", "recheck"};
  return names[static_cast<int>(k)];
}

// Cumulative counts of processed events since the engine was built.
struct EventCounts {
  std::array<std::uint64_t, kEventKinds> by_kind{};
  std::uint64_t stale = 0;       // invalidated predictions popped and redone
  std::uint64_t tc_elastic = 0;  // collisions made elastic by the TC model
  std::uint64_t total() const {
    std::uint64_t s = 0;
    for (auto c : by_kind) s += c;
    return s;
  }
};

// One bottom collision (for the contact-zone pressure of model.md M5): time,
// contact point in pan coordinates (x, y in the bottom plane, origin at C),
// and momentum change of the particle along the bottom normal.
struct BottomHit {
  double time;
  double x, y;
  double impulse;
};

struct Frame {
  double time = 0;        // lab time [s]
  double drive_time = 0;  // time since the drive started (<0: pan at rest)
  double pan_phase = 0;   // omega * drive_time modulo 2 pi, [0, 2 pi)
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> spin;
  EventCounts counts;
  std::vector<BottomHit> bottom_hits;  // since the previous frame
};

}  // namespace panflow::sim
