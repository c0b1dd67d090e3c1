// The command table. Each `panflow <name>` is one Command, defined in its own
// file src/app/cmd_<name>.cpp (options beside the code that reads them) and
// added to the table by a static CommandRegistration there; main() builds the
// command line from the table and runs the chosen command through one error
// handler.
#pragma once

#include <CLI/CLI.hpp>
#include <vector>

namespace panflow::app {

struct Command {
  const char* name;
  const char* help;  // the text --help shows beside the name
  // Position in --help. Static registrations run in no fixed order across
  // files, so the listing order is stated here.
  int listing_order;
  bool listed;  // false: internal (the sweep worker), not shown by --help
  // Declares the command's options on its CLI11 subcommand, bound to storage
  // in the command's file.
  void (*add_options)(CLI::App& command);
  // Runs the command once its options are parsed; returns the exit status.
  int (*run)();
};

// Adds a command to the table (used by CommandRegistration).
void registerCommand(const Command& command);

// The table, in listing order.
std::vector<Command> commands();

struct CommandRegistration {
  explicit CommandRegistration(const Command& command) { registerCommand(command); }
};

// Runs a command and maps what escapes it to the exit statuses of README.md:
// InputError and every other error 1 (bad input, also an output that could
// not be written), PhysicsError 2 (physics failure), with "panflow: error:
// ..." on stderr. Commands return 0, 2 or 130 (interrupted) themselves.
int runWithExitStatus(const Command& command);

}  // namespace panflow::app
