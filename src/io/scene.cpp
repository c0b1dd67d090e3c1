// Scene files (TOML) -> Scene. One table of key descriptors drives parsing,
// validation and the resolved output, so a key is added in exactly one place.
//
// Pipeline: each file is parsed and checked on its own (types, units, ranges
// that do not need sigma) into a "layer" of raw values keyed by descriptor;
// `base` layers are loaded first and overwritten key by key, then the --set
// overrides. Only then are values resolved: sigma first, then lengths given in
// sigma units and the remaining range checks, so "12.5 sigma" follows the
// final sigma (model.md M4 gives most lengths as multiples of sigma).
#include "panflow/io/scene.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <variant>

#include "default_scene.hpp"
#include "panflow/core/error.hpp"

namespace panflow::io {

namespace {

namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------
// Key descriptors

enum class Kind {
  Bool,
  Int,
  Real,
  Length,  // number = metres, or string "<x> sigma|σ|mm|cm|m"
  Angle,   // degrees in the file, radians in the struct
  Phase,   // like Angle, normalised to [0, 2π)
  Text,
  Path,        // "random" or a file path, made absolute against the file's directory
  Enum,        // a string from KeyDesc::names; sets an enum (EnumField) or the name (string)
  Vec3Length,  // array of 3 lengths, each like Length
};

struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  bool in_sigma = false;      // bounds are multiples of the final sigma
  bool even = false;          // Int: also even (video sizes, yuv420p)
  bool power_of_two = false;  // Int: also a power of 2 (MSAA samples)
  bool nonzero = false;       // Vec3Length: not the zero vector
};
// clang-format off
constexpr Range anyValue() { return {}; }
constexpr Range atLeast(double lo) { return {lo, kInf, false, false, false}; }
constexpr Range above(double lo) { return {lo, kInf, true, false, false}; }
constexpr Range closed(double lo, double hi) { return {lo, hi, false, false, false}; }
constexpr Range openClosed(double lo, double hi) { return {lo, hi, true, false, false}; }
constexpr Range closedOpen(double lo, double hi) { return {lo, hi, false, true, false}; }
constexpr Range openOpen(double lo, double hi) { return {lo, hi, true, true, false}; }
constexpr Range aboveSigma() { return {1.0, kInf, true, false, true}; }
constexpr Range evenIn(double lo, double hi) { Range r = closed(lo, hi); r.even = true; return r; }
constexpr Range powerOfTwoIn(double lo, double hi) {
  Range r = closed(lo, hi); r.power_of_two = true; return r;
}
constexpr Range nonzeroVector() { Range r; r.nonzero = true; return r; }
// clang-format on

// An enum member, read and written as the index of its name in KeyDesc::names.
struct EnumField {
  int (*get)(const Scene&);
  void (*set)(Scene&, int);
};

// Accessor of the Scene member a key sets (captureless lambdas -> pointers).
using Field = std::variant<double& (*)(Scene&), long& (*)(Scene&), int& (*)(Scene&),
                           std::uint64_t& (*)(Scene&), bool& (*)(Scene&), std::string& (*)(Scene&),
                           Vec3& (*)(Scene&), EnumField>;
#define PF_FIELD(member) +[](Scene& s) -> decltype(auto) { return (s.member); }
// clang-format off
#define PF_ENUM(member)                                                       \
  EnumField{+[](const Scene& s) { return static_cast<int>(s.member); },      \
            +[](Scene& s, int v) { s.member = static_cast<decltype(s.member)>(v); }}
// clang-format on

// Names of the enum values, in the order of the enum (the value is the index).
using Names = std::span<const std::string_view>;
constexpr std::string_view kCameraPresets[] = {"oblique", "top", "side", "free", "cut-away"};
constexpr std::string_view kColourModes[] = {"uniform", "speed", "height",        "tangential",
                                             "radial",  "spin",  "tracer-radius", "tracer-height"};
constexpr std::string_view kTimeMappings[] = {"real-time", "slow-motion", "time-lapse",
                                              "stroboscopic"};
constexpr auto& kMethods = analysis::EnumNames<Method>::names;
constexpr std::string_view kOverlays[] = {"none", "bottom-arrows", "section"};
constexpr std::string_view kFidelities[] = {"", "preview", "figure", "measurement"};
constexpr std::string_view kDemModels[] = {"linear", "hertz"};
constexpr std::string_view kTrajectories[] = {"none", "extxyz", "lammps",
                                              "vtk"};  // io/trajectory.hpp
constexpr std::string_view kColourMaps[] = {"", "viridis", "magma", "diverging",
                                            "coolwarm"};  // analysis::colourMapNames()
static_assert(std::size(kCameraPresets) == std::size_t(render::CameraPreset::CutAway) + 1);
static_assert(std::size(kColourModes) == std::size_t(render::ColourMode::TracerHeight) + 1);
static_assert(std::size(kTimeMappings) == std::size_t(render::TimeMapping::Stroboscopic) + 1);
static_assert(std::size(kOverlays) == std::size_t(render::Overlay::Section) + 1);
static_assert(std::size(kMethods) == std::size_t(Method::Dem) + 1);
static_assert(std::size(kFidelities) == std::size_t(Fidelity::Measurement) + 1);

struct KeyDesc {
  std::string_view section;  // "" = top level
  std::string_view name;
  Kind kind;
  Field field;
  Range range;
  std::string_view unit;     // for range messages and resolved comments
  double sigma_default = 0;  // Length: default as a multiple of sigma (M4); 0 = struct default
  Names names = {};          // Enum: the valid values
};

// Order = order in the resolved output. Ranges: docs/scenes.md.
// clang-format off
const KeyDesc kKeys[] = {
    {"", "description", Kind::Text, PF_FIELD(description), anyValue(), ""},
    // [physics] model.md M1, M2, M4
    {"physics", "sigma", Kind::Length, PF_FIELD(sim.material.sigma), above(0), "m"},
    {"physics", "mass", Kind::Real, PF_FIELD(sim.material.mass), above(0), "kg"},
    {"physics", "gravity", Kind::Real, PF_FIELD(sim.material.gravity), above(0), "m/s^2"},
    {"physics", "particles", Kind::Int, PF_FIELD(sim.particles), atLeast(1), ""},
    {"physics", "pan_radius", Kind::Length, PF_FIELD(sim.pan.radius), aboveSigma(), "m", 12.5},
    {"physics", "orbit_radius", Kind::Length, PF_FIELD(sim.pan.orbit_radius), atLeast(0), "m", 0.5},
    {"physics", "tilt_deg", Kind::Angle, PF_FIELD(sim.pan.tilt), closedOpen(0, 30), "deg"},
    {"physics", "lid", Kind::Bool, PF_FIELD(sim.pan.has_lid), anyValue(), ""},
    {"physics", "lid_height", Kind::Length, PF_FIELD(sim.pan.lid_height), aboveSigma(), "m", 20.0},
    {"physics", "restitution", Kind::Real,
     PF_FIELD(sim.material.restitution), openClosed(0, 1), ""},
    {"physics", "bottom_restitution", Kind::Real,
     PF_FIELD(sim.material.bottom_restitution), openClosed(0, 1), ""},
    {"physics", "wall_restitution", Kind::Real,
     PF_FIELD(sim.material.wall_restitution), openClosed(0, 1), ""},
    {"physics", "friction", Kind::Real, PF_FIELD(sim.material.friction), atLeast(0), ""},
    {"physics", "beta0", Kind::Real, PF_FIELD(sim.material.beta0), closed(-1, 1), ""},
    {"physics", "velocity_dependent_restitution", Kind::Bool,
     PF_FIELD(sim.material.velocity_dependent_restitution), anyValue(), ""},
    {"physics", "tc_time", Kind::Real, PF_FIELD(sim.material.tc_time), atLeast(0), "s"},
    {"physics", "tc_lift_speed", Kind::Real, PF_FIELD(sim.material.tc_lift_speed), atLeast(0),
     "m/s"},
    // Named approximations (model.md M1 last paragraph; sim::ModelApproximations, and spin in
    // sim::MaterialParams)
    {"physics", "vertical_wall", Kind::Bool, PF_FIELD(sim.approximations.vertical_wall),
     anyValue(), ""},
    {"physics", "small_angle_bottom", Kind::Bool,
     PF_FIELD(sim.approximations.small_angle_bottom), anyValue(), ""},
    {"physics", "spin", Kind::Bool, PF_FIELD(sim.material.spin), anyValue(), ""},
    // [drive] M1
    {"drive", "frequency", Kind::Real, PF_FIELD(sim.pan.frequency), atLeast(0), "Hz"},
    // Ten turns either way: a larger |alpha| is a typo, and near 1e15 deg a double
    // no longer resolves a tenth of a degree after the reduction to [0, 360).
    {"drive", "phase_shift_deg", Kind::Phase, PF_FIELD(sim.pan.phase_shift), closed(-3600, 3600), "deg"},
    // [run]
    {"run", "settle_time", Kind::Real, PF_FIELD(run.settle_time), atLeast(0), "s"},
    {"run", "duration", Kind::Real, PF_FIELD(run.duration), above(0), "s"},
    {"run", "snapshot_interval", Kind::Real, PF_FIELD(run.snapshot_interval), above(0), "s"},
    {"run", "seed", Kind::Int, PF_FIELD(run.seed), atLeast(0), ""},
    {"run", "initial", Kind::Path, PF_FIELD(run.initial), anyValue(), ""},
    {"run", "initial_frame", Kind::Int, PF_FIELD(run.initial_frame), atLeast(-1), ""},
    {"run", "fill_fraction", Kind::Real, PF_FIELD(run.fill_fraction), openClosed(0, 0.5), ""},
    {"run", "fidelity", Kind::Enum, PF_ENUM(run.fidelity), anyValue(), "", 0, kFidelities},
    {"run", "error_target", Kind::Real, PF_FIELD(run.error_target), atLeast(0), "rad/s"},
    {"run", "chart", Kind::Text, PF_FIELD(run.chart), anyValue(), ""},
    // [engine]
    {"engine", "validate", Kind::Bool, PF_FIELD(sim.engine.validate), anyValue(), ""},
    {"engine", "overlap_tolerance", Kind::Real,
     PF_FIELD(sim.engine.overlap_tolerance), atLeast(0), ""},
    {"engine", "storm_window", Kind::Real, PF_FIELD(sim.engine.storm_window), above(0), "s"},
    {"engine", "storm_events", Kind::Int, PF_FIELD(sim.engine.storm_events),
     closed(1, double(sim::EngineOptions::kMaxStormEvents)), ""},
    {"engine", "horizon_fraction", Kind::Real,
     PF_FIELD(sim.engine.horizon_fraction), openClosed(0, 1), ""},
    {"engine", "root_tolerance", Kind::Real, PF_FIELD(sim.engine.root_tolerance), above(0), ""},
    {"engine", "neighbour_shell", Kind::Real, PF_FIELD(sim.engine.neighbour_shell), openClosed(1, 4), ""},
    {"engine", "neighbour_capacity", Kind::Int, PF_FIELD(sim.engine.neighbour_capacity), closed(1, 254), ""},
    {"engine", "cell_factor", Kind::Real, PF_FIELD(sim.engine.cell_factor), atLeast(1), ""},
    {"engine", "reference_queue", Kind::Bool, PF_FIELD(sim.engine.reference_queue), anyValue(), ""},
    {"engine", "record_bottom_hits", Kind::Bool, PF_FIELD(sim.engine.record_bottom_hits), anyValue(), ""},
    {"engine", "method", Kind::Enum, PF_ENUM(method), anyValue(), "", 0, kMethods},
    // [dem] soft-sphere DEM (engine.method = "dem"); defaults: docs/model-choices.md
    {"dem", "model", Kind::Enum, PF_FIELD(dem.model), anyValue(), "", 0, kDemModels},
    {"dem", "stiffness", Kind::Real, PF_FIELD(dem.stiffness), above(0), "N/m (hertz: N/m^1.5)"},
    {"dem", "time_step", Kind::Real, PF_FIELD(dem.time_step), atLeast(0), "s"},
    {"dem", "steps_per_contact", Kind::Real, PF_FIELD(dem.steps_per_contact), atLeast(1), ""},
    {"dem", "tangential_ratio", Kind::Real, PF_FIELD(dem.tangential_ratio), atLeast(0), ""},
    {"dem", "tangential_damping", Kind::Bool, PF_FIELD(dem.tangential_damping), anyValue(), ""},
    {"dem", "max_overlap", Kind::Real, PF_FIELD(dem.max_overlap), openClosed(0, 1), ""},
    // [output]
    {"output", "snapshots", Kind::Bool, PF_FIELD(output.snapshots), anyValue(), ""},
    {"output", "snapshot_stride", Kind::Int, PF_FIELD(output.snapshot_stride), atLeast(1), ""},
    {"output", "measures", Kind::Bool, PF_FIELD(output.measures), anyValue(), ""},
    {"output", "trajectory", Kind::Enum, PF_FIELD(output.trajectory), anyValue(), "", 0, kTrajectories},
    // [render]
    {"render", "width", Kind::Int, PF_FIELD(render.width), evenIn(16, 7680), "px"},
    {"render", "height", Kind::Int, PF_FIELD(render.height), evenIn(16, 7680), "px"},
    {"render", "colour", Kind::Enum, PF_ENUM(render.colour), anyValue(), "", 0, kColourModes},
    {"render", "colour_min", Kind::Real, PF_FIELD(render.colour_min), anyValue(), ""},
    {"render", "colour_max", Kind::Real, PF_FIELD(render.colour_max), anyValue(), ""},
    {"render", "colour_map", Kind::Enum, PF_FIELD(render.colour_map), anyValue(), "", 0, kColourMaps},
    {"render", "overlay", Kind::Enum, PF_ENUM(render.overlay), anyValue(), "", 0, kOverlays},
    {"render", "show_wall", Kind::Bool, PF_FIELD(render.show_wall), anyValue(), ""},
    {"render", "show_lid", Kind::Bool, PF_FIELD(render.show_lid), anyValue(), ""},
    {"render", "show_guides", Kind::Bool, PF_FIELD(render.show_guides), anyValue(), ""},
    {"render", "show_rotation", Kind::Bool, PF_FIELD(render.show_rotation), anyValue(), ""},
    {"render", "wall_height", Kind::Length, PF_FIELD(render.wall_height), atLeast(0), "m"},
    {"render", "samples", Kind::Int, PF_FIELD(render.samples), powerOfTwoIn(1, 8), ""},
    {"render", "show_text", Kind::Bool, PF_FIELD(render.show_text), anyValue(), ""},
    {"render", "show_colour_bar", Kind::Bool, PF_FIELD(render.show_colour_bar), anyValue(), ""},
    {"render", "title", Kind::Text, PF_FIELD(render.title), anyValue(), ""},
    {"render", "fps", Kind::Real, PF_FIELD(render.fps), openClosed(0, 240), "frames/s"},
    {"render", "crf", Kind::Int, PF_FIELD(render.crf), closed(0, 51), ""},
    {"render", "time_mapping", Kind::Enum,
     PF_ENUM(render.time_mapping), anyValue(), "", 0, kTimeMappings},
    {"render", "slow_motion", Kind::Real, PF_FIELD(render.slow_motion), atLeast(1), ""},
    {"render", "time_lapse", Kind::Real, PF_FIELD(render.time_lapse), atLeast(1), ""},
    {"render", "strobe_phase_deg", Kind::Real, PF_FIELD(render.strobe_phase_deg), anyValue(), "deg"},
    {"render", "start", Kind::Real, PF_FIELD(render.start), anyValue(), "s"},
    {"render", "length", Kind::Real, PF_FIELD(render.length), atLeast(0), "s"},
    {"render", "movie", Kind::Bool, PF_FIELD(render.movie), anyValue(), ""},
    {"render", "poster", Kind::Bool, PF_FIELD(render.poster), anyValue(), ""},
    // [render.camera], after the [render] keys: in the resolved output every key
    // after the [render.camera] header belongs to it
    {"render.camera", "preset", Kind::Enum,
     PF_ENUM(render.camera.preset), anyValue(), "", 0, kCameraPresets},
    {"render.camera", "eye", Kind::Vec3Length, PF_FIELD(render.camera.eye), anyValue(), "m"},
    {"render.camera", "target", Kind::Vec3Length, PF_FIELD(render.camera.target), anyValue(), "m"},
    // up is a direction (its length is irrelevant): no unit, no sigma comment
    {"render.camera", "up", Kind::Vec3Length, PF_FIELD(render.camera.up), nonzeroVector(), ""},
    {"render.camera", "fov_deg", Kind::Real, PF_FIELD(render.camera.fov_deg), openOpen(1, 170), "deg"},
    {"render.camera", "follow_pan", Kind::Bool, PF_FIELD(render.camera.follow_pan), anyValue(), ""},
};
// clang-format on
#undef PF_FIELD
#undef PF_ENUM

// Every section of kKeys; "a.b" is the sub-table [a.b].
constexpr std::string_view kSections[] = {"physics", "drive",  "run",    "engine",
                                          "dem",     "output", "render", "render.camera"};
constexpr std::size_t kKeyCount = std::size(kKeys);

std::size_t indexOf(std::string_view section, std::string_view name) {
  for (std::size_t i = 0; i < kKeyCount; ++i)
    if (kKeys[i].section == section && kKeys[i].name == name) return i;
  return kKeyCount;
}
const std::size_t kDescription = indexOf("", "description");
const std::size_t kSigma = indexOf("physics", "sigma");

std::string fullName(std::string_view section, std::string_view name) {
  return section.empty() ? std::string(name) : std::string(section) + "." + std::string(name);
}
std::string fullName(const KeyDesc& k) {
  return fullName(k.section, k.name);
}

// ---------------------------------------------------------------------------
// Formatting

// Shortest text that reads back to the same double, always a TOML float.
std::string formatDouble(double x) {
  char buf[64];
  auto end = std::to_chars(buf, buf + sizeof buf, x).ptr;
  std::string s(buf, end);
  if (std::isfinite(x) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string formatGeneral(double x, int digits) {
  char buf[64];
  auto end = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, digits).ptr;
  return std::string(buf, end);
}

// TOML basic string.
std::string quote(std::string_view s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

// The value as written, for messages.
std::string show(const toml::node& node) {
  if (auto* s = node.as_string()) return quote(s->get());
  if (auto* f = node.as_floating_point()) return formatDouble(f->get());
  if (node.is_table()) return "a table";
  if (auto* a = node.as_array()) {
    std::string out = "[";
    for (const toml::node& e : *a) out += (out.size() > 1 ? ", " : "") + show(e);
    return out + "]";
  }
  std::ostringstream os;
  node.visit([&](const auto& n) { os << n; });
  return os.str();
}

// Degrees that convert back to exactly `rad`, as short as possible (so a
// resolved file says 1.5, not 1.5000000000000002, and still round-trips).
std::string degreesText(double rad) {
  const double deg = radToDeg(rad);
  for (int digits = 1; digits <= 17; ++digits) {
    const std::string text = formatGeneral(deg, digits);
    double back = 0;
    std::from_chars(text.data(), text.data() + text.size(), back);
    if (degToRad(back) == rad) return formatDouble(back);
  }
  double up = deg, down = deg;
  for (int step = 0; step < 64; ++step) {
    up = std::nextafter(up, kInf);
    down = std::nextafter(down, -kInf);
    if (degToRad(up) == rad) return formatDouble(up);
    if (degToRad(down) == rad) return formatDouble(down);
  }
  return formatDouble(deg);
}

}  // namespace

double sceneDegrees(double rad) {
  const std::string text = degreesText(rad);
  double deg = 0;
  std::from_chars(text.data(), text.data() + text.size(), deg);
  return deg;
}

namespace {

std::string rangeText(const KeyDesc& k, double sigma) {
  const Range& r = k.range;
  auto bound = [&](double b) {
    if (!r.in_sigma) return formatGeneral(b, 15);
    return b == 1.0 ? std::string("sigma") : formatGeneral(b, 15) + " sigma";
  };
  std::string text = r.even ? "even and " : r.power_of_two ? "a power of 2 " : "";
  if (std::isfinite(r.lo) && std::isfinite(r.hi))
    text += std::string("in ") + (r.lo_open ? "(" : "[") + bound(r.lo) + ", " + bound(r.hi) +
            (r.hi_open ? ")" : "]");
  else if (std::isfinite(r.lo))
    text += (r.lo_open ? "> " : ">= ") + bound(r.lo);
  else if (std::isfinite(r.hi))
    text += (r.hi_open ? "< " : "<= ") + bound(r.hi);
  else if (k.kind == Kind::Vec3Length)
    text = r.nonzero ? "3 finite lengths, not all zero" : "3 finite lengths";
  else
    text = "finite";
  if (r.in_sigma)
    text += " (sigma = " + formatGeneral(sigma, 15) + " m)";
  else if (!k.unit.empty() && text != "finite" && k.kind != Kind::Vec3Length)
    text += " " + std::string(k.unit);
  return text;
}

// "a", "b", "c" (the valid values of an Enum key).
std::string quotedList(Names names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + quote(n);
  return out;
}

std::string typeExpected(const KeyDesc& k) {
  switch (k.kind) {
    case Kind::Bool:
      return "true or false";
    case Kind::Int:
      return "an integer";
    case Kind::Real:
    case Kind::Angle:
    case Kind::Phase:
      return "a number";
    case Kind::Length:
      return "a length: a number in metres or a string such as \"12.5 sigma\", \"11.5 mm\", "
             "\"1.2 cm\", \"0.14 m\"";
    case Kind::Text:
      return "a string";
    case Kind::Path:
      return "a string: \"random\" or a snapshot file path";
    case Kind::Enum:
      return "a string, one of " + quotedList(k.names);
    case Kind::Vec3Length:
      return "an array of 3 lengths (numbers in metres or strings such as \"30 sigma\"), "
             "e.g. [0.0, \"-40 sigma\", \"30 sigma\"]";
  }
  return "";
}

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

// ---------------------------------------------------------------------------
// Unknown keys: suggest the closest valid one.

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t next =
          std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = row[j];
      row[j] = next;
    }
  }
  return row[b.size()];
}

// Closest candidate: within a few edits, or one name containing the other.
std::optional<std::string> closest(std::string_view word,
                                   const std::vector<std::string_view>& candidates) {
  std::optional<std::string> best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (std::string_view c : candidates) {
    const std::size_t d = editDistance(word, c);
    const bool contains = word.size() >= 3 && (c.find(word) != c.npos || word.find(c) != word.npos);
    if ((d <= std::max<std::size_t>(2, word.size() / 3) || contains) && d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::vector<std::string_view> keysOf(std::string_view section) {
  std::vector<std::string_view> names;
  for (const KeyDesc& k : kKeys)
    if (k.section == section) names.push_back(k.name);
  if (section.empty()) names.insert(names.begin(), "base");
  return names;
}

std::string joined(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

bool isSection(std::string_view name) {
  return std::find(std::begin(kSections), std::end(kSections), name) != std::end(kSections);
}

// `name` in `section` is not a key; `is_table` tells a section from a key.
[[noreturn]] void failUnknown(const std::string& where, std::string_view section,
                              std::string_view name, bool is_table) {
  const std::vector<std::string_view> sections(std::begin(kSections), std::end(kSections));
  const std::string valid_sections = "valid sections: " + joined(sections);
  auto hint = [](std::optional<std::string> s) {
    return s ? "did you mean '" + *s + "'?; " : std::string();
  };
  if (!section.empty() && !isSection(section))
    fail(where, "unknown section '[" + std::string(section) + "]' in key '" +
                    fullName(section, name) + "' (" + hint(closest(section, sections)) +
                    valid_sections + ")");
  const std::string full = fullName(section, name);
  if (isSection(full))  // only from --set: in a file a section that is not a table fails earlier
    fail(where, "'" + full + "' is the section [" + full +
                    "], not a key; set one of its keys: " + joined(keysOf(full)));
  if (is_table && !section.empty())
    fail(where, "unknown section '[" + full + "]' (" + hint(closest(full, sections)) +
                    valid_sections + ")");
  std::optional<std::string> suggestion;
  for (const KeyDesc& k : kKeys)  // the right name in the wrong section
    if (k.name == name && k.section != section) suggestion = fullName(k);
  auto candidates = keysOf(section);
  if (section.empty()) candidates.insert(candidates.end(), sections.begin(), sections.end());
  if (!suggestion) suggestion = closest(name, candidates);
  if (section.empty())
    fail(where, (is_table ? "unknown section '[" + std::string(name) + "]'"
                          : "unknown key '" + std::string(name) + "'") +
                    " (" + hint(suggestion) + valid_sections +
                    "; valid top-level keys: " + joined(keysOf("")) + ")");
  std::string subsections;
  for (std::string_view sub : kSections)
    if (sub.size() > section.size() && sub.starts_with(section) && sub[section.size()] == '.')
      subsections += (subsections.empty() ? "; sub-tables: [" : ", [") + std::string(sub) + "]";
  fail(where, "unknown key '" + full + "' (" + hint(suggestion) +
                  "valid keys: " + joined(keysOf(section)) + subsections + ")");
}

// ---------------------------------------------------------------------------
// Raw values: checked, but lengths in sigma units not yet resolved.

struct Raw {
  std::string where;        // "file:line" or "--set key=value"
  std::string shown;        // the value as written
  std::uint64_t order = 0;  // when it was read: later values (child files, --set) are larger
  bool flag = false;
  std::int64_t integer = 0;
  double number = 0;  // Real, Angle/Phase [deg], Length [m, or sigma if in_sigma]
  bool in_sigma = false;
  std::string text;                 // Text, Path, Enum (the name; `integer` is its index)
  std::array<double, 3> vec{};      // Vec3Length, each component like `number`
  std::array<bool, 3> vec_sigma{};  //   and `in_sigma`
};

using Layer = std::vector<std::optional<Raw>>;  // indexed like kKeys

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == s.npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// "<number> <unit>", unit sigma|σ|mm|cm|m. Dividing by 1000 (not multiplying
// by 1e-3) makes "11.5 mm" exactly the double 0.0115.
bool parseLength(std::string_view s, double& value, bool& in_sigma) {
  s = trim(s);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc{}) return false;
  const std::string_view unit = trim(s.substr(static_cast<std::size_t>(end - s.data())));
  in_sigma = unit == "sigma" || unit == "\xCF\x83";  // σ in UTF-8
  if (unit == "cm")
    value /= 100;
  else if (unit == "mm")
    value /= 1000;
  else if (unit != "m" && !in_sigma)
    return false;
  return true;
}

double numberOf(const toml::node& node) {
  if (auto* i = node.as_integer()) return static_cast<double>(i->get());
  return node.as_floating_point()->get();
}

bool needsSigma(const KeyDesc& k, const Raw& r) {
  if (k.kind == Kind::Vec3Length)
    return k.range.in_sigma ||
           std::find(r.vec_sigma.begin(), r.vec_sigma.end(), true) != r.vec_sigma.end();
  return k.kind == Kind::Length && (r.in_sigma || k.range.in_sigma);
}

// A Vec3Length value in metres.
Vec3 vectorOf(const Raw& r, double sigma) {
  Vec3 v;
  for (int i = 0; i < 3; ++i) v[i] = r.vec_sigma[i] ? r.vec[i] * sigma : r.vec[i];
  return v;
}

std::string vectorText(const Vec3& v, int digits) {
  return "[" + formatGeneral(v.x(), digits) + ", " + formatGeneral(v.y(), digits) + ", " +
         formatGeneral(v.z(), digits) + "]";
}

// Throws unless the value is in the key's range (model.md M4 ranges).
void checkRange(const KeyDesc& k, const Raw& r, double sigma) {
  double v = 0;
  switch (k.kind) {
    case Kind::Int:
      v = static_cast<double>(r.integer);
      break;
    case Kind::Length:
      v = r.in_sigma ? r.number * sigma : r.number;
      break;
    case Kind::Real:
    case Kind::Angle:
    case Kind::Phase:
      v = r.number;
      break;
    case Kind::Vec3Length: {
      const Vec3 m = vectorOf(r, sigma);
      if (m.allFinite() && (!k.range.nonzero || !m.isZero(0))) return;
      const std::string metres = needsSigma(k, r) ? " (" + vectorText(m, 15) + " m)" : "";
      fail(r.where, fullName(k) + " = " + r.shown + metres + " is out of range: must be " +
                        rangeText(k, sigma));
    }
    case Kind::Bool:
    case Kind::Text:
    case Kind::Path:
    case Kind::Enum:
      return;
  }
  const Range& g = k.range;
  const double lo = g.in_sigma ? g.lo * sigma : g.lo, hi = g.in_sigma ? g.hi * sigma : g.hi;
  const bool ok = std::isfinite(v) && (g.lo_open ? v > lo : v >= lo) &&
                  (g.hi_open ? v < hi : v <= hi) && (!g.even || r.integer % 2 == 0) &&
                  (!g.power_of_two || (r.integer > 0 && (r.integer & (r.integer - 1)) == 0));
  if (ok) return;
  const std::string metres = r.in_sigma ? " (" + formatGeneral(v, 15) + " m)" : "";
  fail(r.where,
       fullName(k) + " = " + r.shown + metres + " is out of range: must be " + rangeText(k, sigma));
}

// Type and unit check of one value; ranges too unless they need sigma.
Raw decode(const KeyDesc& k, const toml::node& node, std::string where, const fs::path& dir) {
  static std::atomic<std::uint64_t> counter{0};
  Raw r;
  r.where = std::move(where);
  r.shown = show(node);
  r.order = ++counter;
  auto wrongType = [&] {
    fail(r.where,
         fullName(k) + " = " + r.shown + " has the wrong type: expected " + typeExpected(k));
  };
  switch (k.kind) {
    case Kind::Bool:
      if (!node.is_boolean()) wrongType();
      r.flag = node.as_boolean()->get();
      break;
    case Kind::Int:
      if (!node.is_integer()) wrongType();
      r.integer = node.as_integer()->get();
      break;
    case Kind::Real:
    case Kind::Angle:
    case Kind::Phase:
      if (!node.is_number()) wrongType();
      r.number = numberOf(node);
      break;
    case Kind::Length:
      if (node.is_number()) {
        r.number = numberOf(node);
      } else if (!node.is_string()) {
        wrongType();
      } else if (!parseLength(node.as_string()->get(), r.number, r.in_sigma)) {
        fail(r.where, fullName(k) + " = " + r.shown +
                          " is not a valid length: expected a number in metres or "
                          "\"<number> <unit>\" with unit sigma, mm, cm or m, e.g. \"12.5 sigma\"");
      }
      if (r.in_sigma && &k == &kKeys[kSigma])
        fail(r.where,
             fullName(k) + " = " + r.shown + " cannot be in sigma units: give mm, cm or m");
      break;
    case Kind::Text:
      if (!node.is_string()) wrongType();
      r.text = node.as_string()->get();
      break;
    case Kind::Path: {
      if (!node.is_string()) wrongType();
      r.text = node.as_string()->get();
      if (r.text.empty())
        fail(r.where, fullName(k) + " = \"\" is not valid: expected \"random\" or a file path");
      if (r.text !=
          RunConfig::kRandomInitial) {  // absolute: the resolved scene then reads the same anywhere
        std::error_code ec;
        const fs::path p = fs::absolute(dir / r.text, ec);
        r.text = (ec ? dir / r.text : p).lexically_normal().generic_string();
      }
      break;
    }
    case Kind::Enum: {
      if (!node.is_string()) wrongType();
      r.text = node.as_string()->get();
      const auto it = std::find(k.names.begin(), k.names.end(), r.text);
      if (it == k.names.end()) {
        std::vector<std::string_view> candidates;
        for (std::string_view n : k.names)
          if (!n.empty()) candidates.push_back(n);
        const auto suggestion = closest(r.text, candidates);
        fail(r.where, fullName(k) + " = " + r.shown + " is not valid: must be one of " +
                          quotedList(k.names) +
                          (suggestion ? " (did you mean " + quote(*suggestion) + "?)" : ""));
      }
      r.integer = it - k.names.begin();
      break;
    }
    case Kind::Vec3Length: {
      const toml::array* a = node.as_array();
      if (!a || a->size() != 3) wrongType();
      for (std::size_t i = 0; i < 3; ++i) {
        const toml::node& e = *a->get(i);
        if (e.is_number()) {
          r.vec[i] = numberOf(e);
        } else if (!e.is_string() || !parseLength(e.as_string()->get(), r.vec[i], r.vec_sigma[i])) {
          fail(r.where, fullName(k) + " = " + r.shown + ": component " + std::to_string(i + 1) +
                            " = " + show(e) +
                            " is not a valid length: expected a number in metres or "
                            "\"<number> <unit>\" with unit sigma, mm, cm or m, e.g. \"30 sigma\"");
        }
      }
      break;
    }
  }
  if (!needsSigma(k, r)) checkRange(k, r, 0.0);
  return r;
}

// ---------------------------------------------------------------------------
// Files and inheritance

std::string at(const std::string& file, const toml::node& node) {
  const auto line = node.source().begin.line;
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

std::optional<std::string> readFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct ChainEntry {
  fs::path canonical;
  std::string shown;
};

fs::path canonicalOf(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

// `base_allowed` false: the text must stand alone (a scene embedded in a
// snapshot file), so no file named in it is read.
Layer loadLayer(const std::string& text, const std::string& file, std::vector<ChainEntry>& chain,
                bool base_allowed = true);

// `base = "..."`: the base file's layer, loaded first (relative to `file`).
Layer loadBase(const toml::node& node, const std::string& file, std::vector<ChainEntry>& chain) {
  const std::string where = at(file, node);
  if (!node.is_string())
    fail(where, "base = " + show(node) +
                    " has the wrong type: expected a string (path of the base scene)");
  const std::string& name = node.as_string()->get();
  const fs::path path = fs::path(file).parent_path() / name;
  const std::string shown = path.generic_string();
  const fs::path canonical = canonicalOf(path);
  for (const ChainEntry& e : chain) {
    if (e.canonical != canonical) continue;
    std::string cycle;
    for (const ChainEntry& c : chain) cycle += c.shown + " -> ";
    fail(where, "base = " + quote(name) + " forms an inheritance cycle: " + cycle + shown);
  }
  const auto base_text = readFile(path);
  if (!base_text) fail(where, "base = " + quote(name) + ": cannot open base scene '" + shown + "'");
  chain.push_back({canonical, shown});
  Layer layer = loadLayer(*base_text, shown, chain);
  chain.pop_back();
  layer[kDescription].reset();  // a description belongs to its own file
  return layer;
}

Layer loadLayer(const std::string& text, const std::string& file, std::vector<ChainEntry>& chain,
                bool base_allowed) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    fail(file + ":" + std::to_string(b.line) + ":" + std::to_string(b.column),
         "TOML syntax error: " + std::string(e.description()));
  }
  if (!base_allowed && root.contains("base"))
    fail(at(file, *root.get("base")),
         "base = " + show(*root.get("base")) +
             ": an embedded scene must stand alone (panflow embeds the resolved scene, which has "
             "no base); base is not read here");
  Layer layer = root.contains("base") ? loadBase(*root.get("base"), file, chain) : Layer(kKeyCount);
  const fs::path dir = fs::path(file).parent_path();
  // toml++ iterates a table in key order; the values are decoded in file order
  // (so the first error in the file is the one reported, and later lines count
  // as later changes in checkTogether).
  struct Entry {
    std::string section, name;
    const toml::node* node;
  };
  std::vector<Entry> entries;
  // The keys of `table`, which is `section`; sub-tables such as [render.camera] recurse.
  auto walk = [&](auto& self, const toml::table& table, std::string_view section) -> void {
    for (auto&& [key, node] : table) {
      if (section.empty() && key.str() == "base") continue;
      const std::string sub = fullName(section, key.str());
      if (!isSection(sub)) {
        entries.push_back({std::string(section), std::string(key.str()), &node});
        continue;
      }
      const toml::table* t = node.as_table();
      if (!t)
        fail(at(file, node),
             sub + " = " + show(node) + " has the wrong type: expected a table [" + sub + "]");
      self(self, *t, sub);
    }
  };
  walk(walk, root, "");
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    const auto &pa = a.node->source().begin, &pb = b.node->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  });
  for (const Entry& e : entries) {
    const std::string where = at(file, *e.node);
    const std::size_t i = indexOf(e.section, e.name);
    if (i == kKeyCount) failUnknown(where, e.section, e.name, e.node->is_table());
    layer[i] = decode(kKeys[i], *e.node, where, dir);
  }
  return layer;
}

// "section.key=value"; the value is TOML if it parses as one, else a bare string.
void applyOverride(Layer& layer, const std::string& text) {
  const std::string where = "--set " + text;
  const auto eq = text.find('=');
  if (eq == text.npos) fail(where, "expected section.key=value, e.g. --set drive.frequency=23.4");
  const std::string_view path = trim(std::string_view(text).substr(0, eq));
  const std::string value(trim(std::string_view(text).substr(eq + 1)));
  if (path == "base") fail(where, "base cannot be set on the command line; use it in a scene file");
  const auto dot = path.rfind('.');  // render.camera.eye: section render.camera
  const std::string_view section = dot == path.npos ? std::string_view{} : path.substr(0, dot);
  const std::string_view name = dot == path.npos ? path : path.substr(dot + 1);
  const std::size_t i = indexOf(section, name);
  if (i == kKeyCount) failUnknown(where, section, name, false);

  std::optional<toml::table> parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
  }
  const toml::value<std::string> bare(value);
  const toml::node* node = &bare;
  if (parsed && parsed->size() == 1 && parsed->contains("v")) node = parsed->get("v");
  layer[i] = decode(kKeys[i], *node, where, fs::path{});  // relative paths: against the cwd
}

double physical(const KeyDesc& k, const Raw& r, double sigma) {
  switch (k.kind) {
    case Kind::Length:
      return r.in_sigma ? r.number * sigma : r.number;
    case Kind::Angle:
      return degToRad(r.number);
    case Kind::Phase: {
      double deg = std::fmod(r.number, 360.0);
      if (deg < 0) deg += 360.0;
      const double rad = degToRad(deg);
      return rad < 2 * kPi ? rad : 0.0;
    }
    default:
      return r.number;
  }
}

// Checks that involve several keys, on the final values; errors name the origin
// of the involved value that was read last (the most recent change).
void checkTogether(const Scene& scene, const Layer& layer) {
  auto origin = [&](std::initializer_list<std::string_view> names) {
    const Raw* last = nullptr;
    for (std::string_view n : names) {
      const auto dot = n.rfind('.');
      const std::size_t i = indexOf(n.substr(0, dot), n.substr(dot + 1));
      if (layer[i] && (!last || layer[i]->order > last->order)) last = &*layer[i];
    }
    return last ? last->where : std::string("<struct defaults>");
  };
  const render::RenderConfig& r = scene.render;
  if (r.colour_min > r.colour_max)
    fail(origin({"render.colour_min", "render.colour_max"}),
         "render.colour_min = " + formatGeneral(r.colour_min, 15) +
             " > render.colour_max = " + formatGeneral(r.colour_max, 15) +
             ": the colour-bar range needs min <= max (min = max: automatic)");
  const render::CameraConfig& c = r.camera;
  if (c.preset == render::CameraPreset::Free) {
    const Vec3 view = c.target - c.eye;
    const std::string where = origin(
        {"render.camera.preset", "render.camera.eye", "render.camera.target", "render.camera.up"});
    if (view.isZero(0))
      fail(where, "render.camera.eye = render.camera.target = " + vectorText(c.eye, 15) +
                      " m: the free camera needs eye != target");
    if (view.cross(c.up).norm() <= 1e-9 * view.norm() * c.up.norm())
      fail(where, "render.camera.up = " + vectorText(c.up, 15) +
                      " is along the view direction target - eye = " + vectorText(view, 15) +
                      " m: the free camera needs an up direction across the view");
  }
}

// Final values into a Scene: sigma first, then everything else against it.
Scene resolve(const Layer& layer, std::string name, std::string source) {
  Scene scene;
  scene.name = std::move(name);
  scene.source = std::move(source);
  const double sigma = layer[kSigma] ? layer[kSigma]->number : scene.sim.material.sigma;
  for (std::size_t i = 0; i < kKeyCount; ++i) {
    const KeyDesc& k = kKeys[i];
    if (!layer[i] && k.sigma_default == 0) continue;  // struct default
    Raw r;
    if (layer[i]) {
      r = *layer[i];
      checkRange(k, r, sigma);
    } else {  // a length whose default is a multiple of sigma (M4)
      r.number = k.sigma_default;
      r.in_sigma = true;
    }
    std::visit(
        [&](auto get) {
          if constexpr (std::is_same_v<decltype(get), EnumField>) {
            get.set(scene, static_cast<int>(r.integer));
          } else {
            auto& field = get(scene);
            using T = std::remove_reference_t<decltype(field)>;
            if constexpr (std::is_same_v<T, bool>)
              field = r.flag;
            else if constexpr (std::is_same_v<T, std::string>)
              field = r.text;
            else if constexpr (std::is_integral_v<T>)
              field = static_cast<T>(r.integer);
            else if constexpr (std::is_same_v<T, Vec3>)
              field = vectorOf(r, sigma);
            else
              field = physical(k, r, sigma);
          }
        },
        k.field);
  }
  checkTogether(scene, layer);
  // The app runs settle_time with the pan at rest; the drive starts after it.
  scene.sim.pan.drive_start = scene.run.settle_time;
  return scene;
}

// The scene name becomes a folder name (output/<name>/): no separators, no
// control characters, not "." or ".." (a file "...toml" would otherwise
// write into output/ itself or its parent).
std::string folderSafeName(const std::string& stem) {
  std::string name;
  for (unsigned char c : stem)
    name += (c < 0x20 || c == 0x7f || c == '/' || c == '\\') ? '_' : static_cast<char>(c);
  if (name.find_first_not_of('.') == std::string::npos) name = "scene" + name;
  return name;
}

Scene parseTop(const std::string& text, const std::string& source,
               const std::vector<std::string>& overrides, bool base_allowed = true) {
  std::vector<ChainEntry> chain{{canonicalOf(source), source}};
  Layer layer = loadLayer(text, source, chain, base_allowed);
  for (const std::string& o : overrides) applyOverride(layer, o);
  return resolve(layer, folderSafeName(fs::path(source).stem().string()), source);
}

}  // namespace

std::string_view fidelityName(Fidelity fidelity) {
  return kFidelities[static_cast<std::size_t>(fidelity)];
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
  const auto text = readFile(path);
  if (!text) throw InputError("cannot open scene file '" + path + "'");
  return parseTop(*text, path, overrides);
}

Scene defaultScene(const std::vector<std::string>& overrides) {
  Scene scene = parseTop(std::string(kDefaultSceneToml), "<built-in default>", overrides);
  scene.name = "default";
  return scene;
}

Scene loadSceneOrDefault(const std::string& path, const std::vector<std::string>& overrides) {
  return path.empty() ? defaultScene(overrides) : loadScene(path, overrides);
}

namespace {
template <class Number>
std::string numberSetting(std::string_view key, Number value) {
  char digits[40];
  const auto end = std::to_chars(digits, digits + sizeof digits, value).ptr;
  return std::string(key) + "=" + std::string(digits, end);
}
}  // namespace

std::string setting(std::string_view key, double value) {
  if (std::isnan(value)) return std::string(key) + "=nan";  // to_chars may write "-nan"
  return numberSetting(key, value);
}
std::string setting(std::string_view key, long long value) {
  return numberSetting(key, value);
}
std::string setting(std::string_view key, unsigned long long value) {
  return numberSetting(key, value);
}
std::string setting(std::string_view key, bool value) {
  return std::string(key) + (value ? "=true" : "=false");
}
std::string setting(std::string_view key, std::string_view text) {
  return std::string(key) + "=" + quote(text);
}

Scene parseScene(const std::string& text, const std::string& source,
                 const std::vector<std::string>& overrides) {
  return parseTop(text, source, overrides);
}

Scene parseEmbeddedScene(const std::string& text, const std::string& source,
                         const std::vector<std::string>& overrides) {
  return parseTop(text, source, overrides, false);
}

std::string resolvedSceneToml(const Scene& scene) {
  Scene s = scene;  // the accessors take a mutable Scene
  const double sigma = s.sim.material.sigma;
  std::ostringstream out;
  out << "# Resolved scene '" << s.name << "': every value used. SI units, lengths in m\n"
      << "# (sigma units in the comments), angles in degrees.\n";
  std::string_view section;
  for (const KeyDesc& k : kKeys) {
    if (k.section != section) {
      section = k.section;
      out << "\n[" << section << "]\n";
    }
    std::string comment;
    const std::string value = std::visit(
        [&](auto get) -> std::string {
          if constexpr (std::is_same_v<decltype(get), EnumField>) {
            return quote(k.names[static_cast<std::size_t>(get.get(s))]);
          } else {
            const auto& field = get(s);
            using T = std::remove_cvref_t<decltype(field)>;
            if constexpr (std::is_same_v<T, Vec3>) {
              if (!k.unit.empty()) comment = vectorText(field / sigma, 6) + " sigma";
              return "[" + formatDouble(field.x()) + ", " + formatDouble(field.y()) + ", " +
                     formatDouble(field.z()) + "]";
            } else if constexpr (std::is_same_v<T, bool>)
              return field ? "true" : "false";
            else if constexpr (std::is_same_v<T, std::string>)
              return quote(field);
            else if constexpr (std::is_integral_v<T>)
              return std::to_string(field);
            else {
              if (k.kind == Kind::Angle || k.kind == Kind::Phase) return degreesText(field);
              if (&k == &kKeys[kSigma])
                comment = formatGeneral(field * 1000, 15) + " mm";
              else if (k.kind == Kind::Length)
                comment = formatGeneral(field / sigma, 12) + " sigma";
              else
                comment = k.unit;
              return formatDouble(field);
            }
          }
        },
        k.field);
    out << k.name << " = " << value;
    if (!comment.empty()) out << "  # " << comment;
    out << "\n";
  }
  return out.str();
}

std::string tomlQuote(std::string_view s) {
  return quote(s);
}

}  // namespace panflow::io
