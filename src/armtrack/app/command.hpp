// Subcommand registration: each cmd_<name>.cpp registers one subcommand with a static Registration.
// See docs/design.md, 'Command-line contract'.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace armtrack::app {

using Action = std::function<int()>;
using Setup = std::function<Action(CLI::App&)>;

struct CommandSpec {
  std::string name;
  std::string summary;
  Setup setup;
};

/// All registered subcommands, in registration order.
std::vector<CommandSpec>& command_registry();

struct Registration {
  Registration(std::string name, std::string summary, Setup setup) {
    command_registry().push_back({std::move(name), std::move(summary), std::move(setup)});
  }
};

/// Set by main() when SIGINT/SIGTERM arrives; long-running commands poll it and shut down cleanly.
bool interrupted();

}  // namespace armtrack::app
