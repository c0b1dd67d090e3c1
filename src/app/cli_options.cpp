#include "cli_options.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace panflow::app {

namespace {
// The whole text as a number, or the message saying it is not one.
std::string parseNumber(const std::string& text, double& x) {
  char* end = nullptr;
  x = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0') return "'" + text + "' is not a number";
  return "";
}
}  // namespace

const CLI::Validator& positiveNumber() {
  static const CLI::Validator validator(
      [](std::string& text) -> std::string {
        double x;
        if (std::string error = parseNumber(text, x); !error.empty()) return error;
        if (!std::isfinite(x) || !(x > 0) || !std::isnormal(x))
          return "'" + text + "' must be a finite number > 0 (and not below 2.2e-308)";
        return "";
      },
      "POSITIVE", "positive finite number");
  return validator;
}

const CLI::Validator& finiteNumber() {
  static const CLI::Validator validator(
      [](std::string& text) -> std::string {
        double x;
        if (std::string error = parseNumber(text, x); !error.empty()) return error;
        if (!std::isfinite(x)) return "'" + text + "' must be a finite number";
        return "";
      },
      "NUMBER", "finite number");
  return validator;
}

void addSceneArgs(CLI::App& command, SceneArgs& args) {
  command.add_option("SCENE", args.scene,
                     "scene file (TOML, see docs/scenes.md); omitted: the built-in default scene "
                     "(scenes/default.toml)");
  command
      .add_option("--set", args.sets,
                  "override a scene value, e.g. --set drive.frequency=23.4 --set "
                  "'physics.pan_radius=\"33 sigma\"' (repeatable, applied in order)")
      ->type_name("SECTION.KEY=VALUE");
  command
      .add_option("--duration", args.duration,
                  "driven time to simulate [s] (overrides run.duration)")
      ->check(positiveNumber());
  command.add_flag("--validate", args.validate,
                   "validation mode: check overlaps, containment and cells after every event");
  command
      .add_option("--wall-limit", args.wall_limit,
                  "stop the run with a diagnosis after this many wall seconds (default: derived "
                  "from the scene's estimate, 10 min to 1 day)")
      ->check(positiveNumber());
}

io::Scene loadScene(const SceneArgs& args) {
  std::vector<std::string> sets = args.sets;
  if (args.duration > 0) sets.push_back(io::setting("run.duration", args.duration));
  if (args.validate) sets.push_back(io::setting("engine.validate", true));
  return io::loadSceneOrDefault(args.scene, sets);
}

void addQuietFlag(CLI::App& command, bool& progress, const std::string& help) {
  command.add_flag_callback(
      "--quiet,-q", [&progress] { progress = false; }, help);
}

void addSetOption(CLI::App& command, std::vector<std::string>& sets, const std::string& help) {
  command.add_option("--set", sets, help)->type_name("SECTION.KEY=VALUE");
}

void addFormatArg(CLI::App& command, std::vector<std::string>& formats) {
  command
      .add_option("--format", formats,
                  "figure formats: png, svg, pdf (repeatable or comma-separated; default png)")
      ->delimiter(',')
      ->type_name("png|svg|pdf");
}

std::string selfPath() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

}  // namespace panflow::app
