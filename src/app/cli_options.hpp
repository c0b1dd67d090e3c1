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
// Times and angles of any sign: finite (not NaN or inf).
const CLI::Validator& finiteNumber();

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

// --quiet,-q: turns `progress` (a progress bar or progress lines) off.
void addQuietFlag(CLI::App& command, bool& progress, const std::string& help = "no progress bar");

// --set SECTION.KEY=VALUE, repeatable.
void addSetOption(CLI::App& command, std::vector<std::string>& sets,
                  const std::string& help = "override a scene value (repeatable)");

// The options every many-run job (sweep, chart, stability) takes: --set for
// every run, --jobs, --out (described by out_help) and --quiet, into the
// job's options (its sets, jobs, out_dir and progress).
template <typename JobOptions>
void addJobArgs(CLI::App& command, JobOptions& options, const std::string& out_help) {
  addSetOption(command, options.sets, "override a scene value for every run (repeatable)");
  command.add_option("--jobs,-j", options.jobs, "worker processes (default: the number of cores)")
      ->check(CLI::NonNegativeNumber);
  command.add_option("--out", options.out_dir, out_help);
  addQuietFlag(command, options.progress, "no progress lines");
}

// --format png|svg|pdf for the commands that write figures.
void addFormatArg(CLI::App& command, std::vector<std::string>& formats);

// This executable, for the worker processes of the many-run jobs.
std::string selfPath();

}  // namespace panflow::app
