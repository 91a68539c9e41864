// armtrack — prosthetic arm tracking for VR rehabilitation. Entry point of the command line.
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/git_revision.hpp"  // generated in the build tree (app/CMakeLists.txt)
#include "armtrack/core/error.hpp"
#include "armtrack/core/interrupt.hpp"

namespace armtrack::app {

std::vector<CommandSpec>& command_registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}

bool interrupted() { return interrupt_requested(); }

}  // namespace armtrack::app

int main(int argc, char** argv) {
  using namespace armtrack;
  install_interrupt_handlers();
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);  // past a file-size limit write() fails (EFBIG): one error

  CLI::App cli{"armtrack — tracks a prosthetic arm (IMU + hook-cable sensor) for VR rehabilitation"};
  cli.set_version_flag("--version", std::string("armtrack ") + ARMTRACK_VERSION + " (git " +
                                        ARMTRACK_GIT_REVISION + ")");
  cli.require_subcommand(1);
  cli.fallthrough(false);

  auto& specs = app::command_registry();
  std::sort(specs.begin(), specs.end(),
            [](const app::CommandSpec& a, const app::CommandSpec& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, app::Action>> actions;
  for (auto& spec : specs) {
    CLI::App* sub = cli.add_subcommand(spec.name, spec.summary);
    actions.emplace_back(sub, spec.setup(*sub));
  }

  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "armtrack: " << e.what() << " (see armtrack --help)\n";
    return 2;
  }

  for (auto& [sub, action] : actions) {
    if (!sub->parsed()) continue;
    try {
      return action();
    } catch (const Interrupted& e) {
      std::cerr << "armtrack " << sub->get_name() << ": " << e.what() << "\n";
      return 130;
    } catch (const UsageError& e) {
      std::cerr << "armtrack " << sub->get_name() << ": " << e.what() << "\n";
      return 2;
    } catch (const InputError& e) {
      std::cerr << "armtrack " << sub->get_name() << ": " << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "armtrack " << sub->get_name() << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  return 2;
}
