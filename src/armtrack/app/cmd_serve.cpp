// `armtrack serve`: the live tracking server — board (serial port or the emulated board) →
// arm tracker → the browser viewer over HTTP/WebSocket, OSC/VMC and MQTT; records the session.
#include "armtrack/app/command.hpp"
#include "armtrack/app/emulated_board.hpp"
#include "armtrack/app/live_options.hpp"

namespace armtrack::app {
namespace {

const Registration reg{
    "serve", "Live tracking server: board or emulator → arm pose → browser viewer, OSC, MQTT",
    [](CLI::App& sub) {
      auto o = std::make_shared<LiveOptions>();
      auto emulate = std::make_shared<bool>(false);
      auto* port = sub.add_option("--port", o->port,
                                  "Serial device of the sensor board (e.g. /dev/rfcomm0)");
      auto* emu = sub.add_flag("--emulate", *emulate,
                               "Use the emulated board (on a pseudo-terminal) instead of a port");
      port->excludes(emu);
      sub.add_option("--scenario", o->scenario, "Scenario the emulated board plays")
          ->capture_default_str();
      sub.add_option("--seed", o->seed,
                     "Seed of the emulated scenario and of the exercises' target placement")
          ->capture_default_str();
      sub.add_option("--arm-config", o->session.arm_config,
                     "arm.json (segments, mountings, sensors); required with --port");
      sub.add_option("--rate", o->session.rate_hz,
                     "Sample rate to configure, Hz (default: arm.json's rate_hz)");
      sub.add_option("--segments", o->segments,
                     "Segment of each sensor id of a real board (default upper_arm forearm)")
          ->delimiter(',');
      add_live_options(sub, o);
      return [o, emulate] {
        if (o->port.empty() && !*emulate) throw UsageError("give --port DEVICE or --emulate");
        return run_live_session(*o, "serve", [o]() -> std::unique_ptr<live::BoardLink> {
          if (!o->port.empty())
            return std::make_unique<live::SerialBoardLink>(o->port, o->segments);
          return std::make_unique<EmulatedBoard>(o->scenario, o->seed);
        });
      };
    }};

}  // namespace
}  // namespace armtrack::app
