// Scene files (TOML): parsed once into plain definition structs that the app
// uses to build the engine and the outputs. Unknown keys, wrong types and
// out-of-range values are InputErrors naming file, line, key, value and the
// valid range.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "panflow/analysis/outcomes.hpp"
#include "panflow/dem/contact.hpp"
#include "panflow/render/config.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::io {

// run.fidelity: a purpose instead of a method (app/fidelity.hpp); AsGiven
// runs the scene as it is.
enum class Fidelity { AsGiven, Preview, Figure, Measurement };
// "" (AsGiven), "preview", "figure", "measurement": the scene file's names.
std::string_view fidelityName(Fidelity fidelity);

struct RunConfig {
  double settle_time = 0.1;         // [s] pan at rest, particles settle under gravity
  double duration = 4.0;            // [s] driven time after the settle
  double snapshot_interval = 1e-3;  // [s] frames handed to analysis/outputs
  std::uint64_t seed = 1;
  std::string initial = "random";  // "random" or a snapshot file path
  long initial_frame = -1;         // frame of the snapshot file, -1 = last
  double fill_fraction = 0.35;     // random bed: volume fraction of the initial loose packing
  // Purpose instead of a method (app/fidelity.hpp): AsGiven runs the scene
  // as given; Preview | Figure | Measurement or error_target > 0 [rad/s]
  // pick the cheapest chart setting that meets it. chart: a chart.csv of
  // `panflow chart` ("" = the built-in one).
  Fidelity fidelity = Fidelity::AsGiven;
  double error_target = 0;
  std::string chart;
  // A random bed settled from t = 0, rather than a saved frame.
  bool randomInitial() const { return initial == kRandomInitial; }
  static constexpr std::string_view kRandomInitial = "random";
};

struct OutputConfig {
  bool snapshots = true;      // write snapshots.pfs
  long snapshot_stride = 10;  // write every k-th frame to the snapshot file
  bool measures = true;       // write measures.csv
  // Also write the snapshot frames as a trajectory other tools open: "none",
  // "extxyz", "lammps" or "vtk" (io/trajectory.hpp).
  std::string trajectory = "none";
};

// engine.method, the simulation method a scene runs with (named in
// analysis/outcomes.hpp, since results record it too).
using Method = analysis::Method;

struct Scene {
  std::string name;         // file stem, e.g. "default"
  std::string source;       // path of the scene file ("<built-in default>" for the default)
  std::string description;  // free text of the top file (not inherited from a base)
  sim::SimConfig sim;
  // engine.method: "event-driven" (the exact model, M3) or "dem" (the
  // soft-sphere approximation of module dem, with the [dem] settings).
  Method method = Method::EventDriven;
  dem::DemParams dem;
  RunConfig run;
  OutputConfig output;
  render::RenderConfig render;
};

// Reads a scene file (following `base = "..."` inheritance, relative to the
// including file), then applies overrides of the form "section.key=value" in
// order. Throws InputError.
Scene loadScene(const std::string& path, const std::vector<std::string>& overrides = {});

// The built-in default scene (scenes/default.toml, embedded at build time),
// with overrides.
Scene defaultScene(const std::vector<std::string>& overrides = {});

// The scene file at `path`, or the built-in default scene if `path` is empty.
Scene loadSceneOrDefault(const std::string& path, const std::vector<std::string>& overrides = {});

// An override "section.key=value" that sets exactly this value: numbers are
// written shortest round-trip (1e-7 stays 1e-7), strings as TOML strings.
std::string setting(std::string_view key, double value);
std::string setting(std::string_view key, long long value);
std::string setting(std::string_view key, unsigned long long value);
std::string setting(std::string_view key, bool value);
std::string setting(std::string_view key, std::string_view text);
inline std::string setting(std::string_view key, int value) {
  return setting(key, static_cast<long long>(value));
}
inline std::string setting(std::string_view key, long value) {
  return setting(key, static_cast<long long>(value));
}
inline std::string setting(std::string_view key, unsigned long value) {
  return setting(key, static_cast<unsigned long long>(value));
}
inline std::string setting(std::string_view key, const char* text) {
  return setting(key, std::string_view(text));
}
inline std::string setting(std::string_view key, const std::string& text) {
  return setting(key, std::string_view(text));
}

// Parses scene text; `source` names it in error messages.
Scene parseScene(const std::string& text, const std::string& source,
                 const std::vector<std::string>& overrides = {});

// Parses the scene text a snapshot file carries: as parseScene, but the text
// must stand alone (a `base` key is an error), so a damaged or hostile file
// cannot make panflow read another file.
Scene parseEmbeddedScene(const std::string& text, const std::string& source,
                         const std::vector<std::string>& overrides = {});

// A TOML basic string of s (quotes, escapes), as the resolved scene writes them.
std::string tomlQuote(std::string_view s);

// Every value used, as TOML that loadScene() reads back to the same Scene.
std::string resolvedSceneToml(const Scene& scene);

// The degrees a resolved scene writes for an angle of `rad` radians: the
// shortest decimal that converts back to exactly `rad` (15, not
// 14.999999999999998), so tables and point names agree with the scene.
double sceneDegrees(double rad);

}  // namespace panflow::io
