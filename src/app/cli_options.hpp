// Options that several commands share, declared once so that they read the
// same in every command's --help.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "panflow/io/scene.hpp"

namespace panflow::app {

// Durations, counts and other positive values: finite, > 0 and not subnormal
// (CLI11's PositiveNumber lets NaN through, and a subnormal time is a typo).
const CLI::Validator& positiveNumber();

// SCENE, --set, --duration, --validate and --wall-limit of simulate and run.
struct SceneArgs {
  std::string scene;
  std::vector<std::string> sets;
  double duration = -1;
  bool validate = false;
  double wall_limit = 0;  // --wall-limit [s]; 0: derived from the scene (run_budget.hpp)
};
void addSceneArgs(CLI::App& command, SceneArgs& args);
// The scene file (or the built-in default) with the arguments applied.
io::Scene loadScene(const SceneArgs& args);

// The options every many-run job (sweep, chart, stability) takes.
void addJobArgs(CLI::App& command, std::vector<std::string>& sets, int& jobs, std::string& out_dir,
                bool& quiet, const std::string& out_help);

// --format png|svg|pdf for the commands that write figures.
void addFormatArg(CLI::App& command, std::vector<std::string>& formats);

// This executable, for the worker processes of the many-run jobs.
std::string selfPath();

}  // namespace panflow::app
