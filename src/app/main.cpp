// panflow command line: the commands of the table (command.hpp), each defined
// in src/app/cmd_<name>.cpp.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"
#include "interrupt.hpp"
#include "panflow/core/version.hpp"
#include "panflow/io/provenance.hpp"

namespace {

int runCommandLine(int argc, char** argv) {
  CLI::App app{
      "panflow: event-driven hard-sphere simulation of a granular bed in a vibrating, tilted "
      "cylindrical pan (Baran et al., PRE 2006), with measures of the tangential and radial "
      "circulation.\nPhysics: the model (docs/model.md, sections M1-M5) and docs/model-choices.md; "
      "scene format: docs/scenes.md."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("panflow ") + panflow::version());

  std::vector<std::pair<CLI::App*, panflow::app::Command>> subcommands;
  for (const panflow::app::Command& command : panflow::app::commands()) {
    CLI::App* sub = app.add_subcommand(command.name, command.help);
    if (!command.listed) sub->group("");
    command.add_options(*sub);
    subcommands.emplace_back(sub, command);
  }

  // No command, or a word that is none (CLI11 would say only "A subcommand
  // is required"): name it and the commands there are.
  const bool option_first = argc > 1 && argv[1][0] == '-';
  if (!option_first) {
    std::string names;
    bool known = false;
    for (const auto& [sub, command] : subcommands) {
      known = known || (argc > 1 && command.name == std::string(argv[1]));
      if (command.listed) names += std::string(names.empty() ? "" : ", ") + command.name;
    }
    if (!known) {
      const std::string what =
          argc > 1 ? "unknown command '" + std::string(argv[1]) + "'" : "no command given";
      std::fprintf(stderr, "panflow: error: %s; the commands are %s (panflow --help)\n",
                   what.c_str(), names.c_str());
      return 1;
    }
  }

  // Command-line errors are bad input: exit 1 as documented (CLI11 would
  // use its own codes, 105-109); --help and --version exit 0.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  panflow::io::setCommandLine(argc, argv);

  for (const auto& [sub, command] : subcommands)
    if (*sub) return panflow::app::runWithExitStatus(command);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // First of all, so that a signal during start-up is already handled.
  panflow::app::installStopHandlers();
  // A forced exit under way (interrupt.hpp) ends the process, not main's
  // return: endOfMain waits for it instead of running the static destructors.
  return panflow::app::endOfMain(runCommandLine(argc, argv));
}
