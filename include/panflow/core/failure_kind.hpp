// What kind of failure stopped a run. Code compares the enum; its name
// appears only in text: a diagnosis starts with "[name] " (failureText), and
// a stored diagnosis is read back with failureKindOfText.
#pragma once

#include <cstddef>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>

namespace panflow {

// The engine's physics failures (overlap, escape, non-finite state, DEM
// energy growth, event storm, time going backwards, a particle outside the
// cell grid), the run's own stops (work or wall-time budget, an output that
// could not be written), and Failed for a failure whose text names no kind.
enum class FailureKind { Overlap, Escape, Nan, Energy, Storm, Time, Grid, Budget, Output, Failed };

// The one name table, in the order of the enum.
inline constexpr std::string_view kFailureKindNames[] = {
    "overlap", "escape", "nan", "energy", "storm", "time", "grid", "budget", "output", "failed"};
static_assert(std::size(kFailureKindNames) == static_cast<std::size_t>(FailureKind::Failed) + 1);

inline std::string_view nameOf(FailureKind kind) {
  return kFailureKindNames[static_cast<std::size_t>(kind)];
}

// "" for no failure.
inline std::string_view nameOf(const std::optional<FailureKind>& kind) {
  return kind ? nameOf(*kind) : std::string_view();
}

// "[kind] message": how a failure is written in summaries, point files and
// on stderr.
inline std::string failureText(FailureKind kind, std::string_view message) {
  std::string text = "[";
  text.append(nameOf(kind)).append("] ").append(message);
  return text;
}

// The kind a stored diagnosis names in its "[kind]" prefix; Failed when it
// names none (e.g. "replica 2 (seed 8): ...") or one this version does not know.
inline FailureKind failureKindOfText(std::string_view text) {
  const std::size_t close = text.find(']');
  if (text.size() < 2 || text[0] != '[' || close == std::string_view::npos)
    return FailureKind::Failed;
  const std::string_view name = text.substr(1, close - 1);
  for (std::size_t i = 0; i < std::size(kFailureKindNames); ++i)
    if (kFailureKindNames[i] == name) return static_cast<FailureKind>(i);
  return FailureKind::Failed;
}

}  // namespace panflow
