// `armtrack demo`: the emulated board plays the `training-session` scenario (a simulated patient
// doing the default plan) on a pty; tracked, scored and shown in the viewer. See docs/streaming.md.
#include "armtrack/app/command.hpp"
#include "armtrack/app/emulated_board.hpp"
#include "armtrack/app/live_options.hpp"

namespace armtrack::app {
namespace {

const Registration reg{
    "demo", "Emulated board playing a training session → live arm and exercises in the browser",
    [](CLI::App& sub) {
      auto o = std::make_shared<LiveOptions>();
      o->any_port_if_busy = true;
      o->scenario = "training-session";  // the simulated patient doing the default plan
      sub.add_option("--scenario", o->scenario, "Scenario the emulated board plays")
          ->capture_default_str();
      sub.add_option("--seed", o->seed,
                     "Seed of the scenario and of the exercises' target placement")
          ->capture_default_str();
      add_live_options(sub, o);
      return [o] {
        return run_live_session(
            *o, "demo", [o] { return std::make_unique<EmulatedBoard>(o->scenario, o->seed); });
      };
    }};

}  // namespace
}  // namespace armtrack::app
