// `armtrack demo`: the emulated board plays the `rehab-session` scenario on a pty; it is acquired,
// tracked and shown in the browser viewer. See docs/streaming.md (and the README).
#include "armtrack/app/command.hpp"
#include "armtrack/app/emulated_board.hpp"
#include "armtrack/app/live_options.hpp"

namespace armtrack::app {
namespace {

const Registration reg{
    "demo", "Emulated board playing a rehabilitation session → live arm in the browser viewer",
    [](CLI::App& sub) {
      auto o = std::make_shared<LiveOptions>();
      o->any_port_if_busy = true;
      sub.add_option("--scenario", o->scenario, "Scenario the emulated board plays")
          ->capture_default_str();
      sub.add_option("--seed", o->seed, "Seed of the scenario")->capture_default_str();
      add_live_options(sub, o);
      return [o] {
        return run_live_session(*o, "demo", [o] {
          return std::make_unique<EmulatedBoard>(o->scenario, o->seed);
        });
      };
    }};

}  // namespace
}  // namespace armtrack::app
