// `armtrack simulate`: a scenario through the emulated board offline, writing device.bin, imu.csv,
// truth.csv/json, profile.json, arm.json and the scenario's extra files. See docs/simulation.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::simulate {

struct ScenarioRun {
  std::string scenario;       ///< a name of sim::list_scenarios()
  double seconds = 0.0;       ///< length, s (0: the scenario's default)
  std::uint64_t seed = 1;     ///< seed of every random draw
  std::string profile;        ///< IMU error profile JSON file ("": the default profile)
  bool errors = true;         ///< false: ideal sensors
  /// Hook-cable sensor model: "cs109av" (the thesis' sensor) or "foreign" (sim/cable_foreign:
  /// another sensor and cable, its parameters drawn from the seed).
  std::string cable_model = "cs109av";
  protocol::WireFormat wire;  ///< frame format and encoding of device.bin
  std::filesystem::path output;  ///< output folder (created if missing)
};

struct ScenarioRunResult {
  std::uint64_t rows = 0;        ///< samples (counters with every IMU's frame) written
  std::uint64_t incomplete = 0;  ///< counters that lost a frame on the link
  double duration_s = 0.0;       ///< the scenario's length, s
  double rate_hz = 0.0;          ///< the board's sample rate (from its period in µs), Hz
};

struct ScenarioRunHooks {
  /// Called after every chunk of device time: the scenario's length (s) and the percentage done.
  std::function<void(double total_s, int percent)> progress;
  /// Polled before every chunk; true aborts with InputError and writes nothing.
  std::function<bool()> interrupted;
};

/// Throws UsageError for an unknown scenario or a format that cannot carry it, InputError for
/// an output folder that cannot be created or a file that cannot be written.
ScenarioRunResult run_scenario(const ScenarioRun& run, const ScenarioRunHooks& hooks = {});

}  // namespace armtrack::simulate
