// The typed outcomes that results carry from a run to its files and figures:
// how a run ended, which method ran it, the regime and directions of the
// classification (regime.hpp, docs/model.md M5) and a stability cell's
// verdict. Code compares these enums; only files hold their names. Each enum
// has one name table here (EnumNames), written with nameOf() and read back
// with parseName(), whose error names the file, the key, the value and the
// valid names.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace panflow::analysis {

// How a run ended.
enum class RunStatus { Completed, Interrupted, Failed };
// The simulation method (engine.method): the event-driven model (M3) or the
// soft-sphere DEM.
enum class Method { EventDriven, Dem };
// The regimes of the classifier (regime.hpp).
enum class Regime { Heap, Toroidal, TwoRoll, Gas, Borderline };
// The mean circulation relative to the pan's rotation: with, against, or no
// significant direction.
enum class Tangential { With, Against, None };
// The radial circulation along the top surface: outward, inward, or none.
enum class Radial { Outward, Inward, None };
// A stability-map cell: completed with quiet diagnostics, completed over the
// cost limit, or stopped with a diagnosis.
enum class StabilityStatus { Valid, Slow, Failed };

// The names of an enum's values, in the order of the enum (the value is the
// index).
template <typename Enum>
struct EnumNames;
template <>
struct EnumNames<RunStatus> {
  static constexpr std::string_view names[] = {"completed", "interrupted", "failed"};
};
template <>
struct EnumNames<Method> {
  static constexpr std::string_view names[] = {"event-driven", "dem"};
};
template <>
struct EnumNames<Regime> {
  static constexpr std::string_view names[] = {"heap", "toroidal", "two-roll", "gas", "borderline"};
};
template <>
struct EnumNames<Tangential> {
  static constexpr std::string_view names[] = {"with", "against", "none"};
};
template <>
struct EnumNames<Radial> {
  static constexpr std::string_view names[] = {"outward", "inward", "none"};
};
template <>
struct EnumNames<StabilityStatus> {
  static constexpr std::string_view names[] = {"valid", "slow", "failed"};
};

template <typename Enum>
std::string_view nameOf(Enum value) {
  return EnumNames<Enum>::names[static_cast<std::size_t>(value)];
}
// "" for a value a result does not have (a failed point has no regime).
template <typename Enum>
std::string_view nameOf(const std::optional<Enum>& value) {
  return value ? nameOf(*value) : std::string_view();
}

// Throws InputError "<file>: <key> = "<value>" is not one of: a, b, c".
[[noreturn]] void throwUnknownName(std::string_view file, std::string_view key,
                                   std::string_view value, std::span<const std::string_view> valid);

// The value named `text`; InputError naming file, key, text and the valid
// names otherwise.
template <typename Enum>
Enum parseName(std::string_view text, std::string_view file, std::string_view key) {
  const auto& names = EnumNames<Enum>::names;
  for (std::size_t i = 0; i < std::size(names); ++i)
    if (names[i] == text) return static_cast<Enum>(i);
  throwUnknownName(file, key, text, names);
}
// As parseName, with "" read as no value.
template <typename Enum>
std::optional<Enum> parseOptionalName(std::string_view text, std::string_view file,
                                      std::string_view key) {
  if (text.empty()) return std::nullopt;
  return parseName<Enum>(text, file, key);
}

}  // namespace panflow::analysis
