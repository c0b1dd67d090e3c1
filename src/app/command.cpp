#include "command.hpp"

#include <algorithm>
#include <cstdio>
#include <new>
#include <stdexcept>
#include <string>

#include "panflow/core/error.hpp"

namespace panflow::app {

namespace {

std::vector<Command>& table() {
  static std::vector<Command> commands;  // built during static initialisation
  return commands;
}

// Exit statuses of README.md ("Exit status").
constexpr int kBadInput = 1;
constexpr int kPhysicsFailure = 2;

int fail(int status, const std::string& message) {
  std::fprintf(stderr, "panflow: error: %s\n", message.c_str());
  return status;
}

}  // namespace

void registerCommand(const Command& command) {
  table().push_back(command);
}

std::vector<Command> commands() {
  std::vector<Command> sorted = table();
  std::stable_sort(sorted.begin(), sorted.end(), [](const Command& a, const Command& b) {
    return a.listing_order < b.listing_order;
  });
  return sorted;
}

int runWithExitStatus(const Command& command) {
  try {
    return command.run();
  } catch (const PhysicsError& e) {
    return fail(kPhysicsFailure, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kBadInput,
                "out of memory: a setting asks for more memory than there is (check the sizes: "
                "physics.particles, physics.pan_radius, physics.lid_height, physics.orbit_radius, "
                "engine.cell_factor, render.width and render.height)");
  } catch (const std::length_error& e) {
    return fail(kBadInput, std::string("a setting asks for an impossibly large array (") +
                               e.what() +
                               "); check the sizes: physics.particles, physics.pan_radius, "
                               "physics.lid_height, physics.orbit_radius, engine.cell_factor");
  } catch (const std::exception& e) {  // InputError, Error (an output not written), others
    return fail(kBadInput, e.what());
  }
}

}  // namespace panflow::app
