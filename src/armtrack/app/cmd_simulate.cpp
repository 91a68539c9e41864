// `armtrack simulate`: runs a scenario offline through the emulated sensor board
// (simulate/run_scenario.hpp) and writes its files into the output folder.
#include <cstdio>
#include <iostream>

#include "armtrack/app/command.hpp"
#include "armtrack/app/progress.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/sim/scenario.hpp"
#include "armtrack/simulate/run_scenario.hpp"
#include "armtrack/simulate/training_patient.hpp"

namespace armtrack::app {
namespace {

struct SimulateOptions {
  std::string scenario;
  double seconds = 0.0;
  std::uint64_t seed = 1;
  std::string output;
  std::string profile;
  bool no_errors = false;
  bool list = false;
  std::string format = "armtrack";
  std::string mode = "binary";
  std::string cable_model = "cs109av";
};

std::string scenario_table() {
  simulate::register_training_scenarios();
  std::string s = "Scenarios (--scenario NAME; default length in brackets):\n";
  for (const sim::ScenarioInfo& info : sim::list_scenarios()) {
    char len[32] = "";
    if (info.default_seconds > 0) std::snprintf(len, sizeof len, " [%gs]", info.default_seconds);
    std::string name = info.name;
    name.resize(std::max<std::size_t>(name.size(), 22), ' ');
    s += "  " + name + " " + info.summary + len + "\n";
  }
  return s;
}

int run_simulate(const SimulateOptions& o) {
  if (o.list) {
    simulate::register_training_scenarios();
    for (const sim::ScenarioInfo& info : sim::list_scenarios()) std::cout << info.name << "\n";
    return 0;
  }
  if (o.scenario.empty()) throw UsageError("--scenario NAME is required (see --help for the list)");
  if (o.output.empty()) throw UsageError("--output DIR is required");
  protocol::WireFormat wire;
  if (!protocol::parse_format(o.format, wire.format)) {
    throw UsageError("--format must be thesis or armtrack (got '" + o.format + "')");
  }
  if (!protocol::parse_encoding(o.mode, wire.encoding)) {
    throw UsageError("--mode must be ascii or binary (got '" + o.mode + "')");
  }

  simulate::ScenarioRun run;
  run.scenario = o.scenario;
  run.seconds = o.seconds;
  run.seed = o.seed;
  run.profile = o.profile;
  run.errors = !o.no_errors;
  run.cable_model = o.cable_model;
  run.wire = wire;
  run.output = o.output;
  ProgressLine progress("simulate");
  simulate::ScenarioRunHooks hooks;
  hooks.interrupted = interrupted;
  hooks.progress = [&progress](double duration, int percent) {
    if (duration > 600) progress.percent(percent);  // shorter runs take a few seconds
  };
  const simulate::ScenarioRunResult r = simulate::run_scenario(run, hooks);
  if (r.duration_s > 600) progress.percent(100);
  std::cerr << "simulate: " << o.scenario << ": " << r.rows << " samples (" << r.duration_s
            << " s at " << r.rate_hz << " Hz) written to " << run.output.string();
  if (r.incomplete) std::cerr << "; " << r.incomplete << " samples lost on the link";
  std::cerr << "\n";
  return 0;
}

const Registration reg{
    "simulate", "Simulate a scenario: IMU CSV, ground truth and device byte stream",
    [](CLI::App& sub) {
      auto o = std::make_shared<SimulateOptions>();
      sub.add_option("--scenario", o->scenario, "Scenario to run (list below)");
      sub.add_option("--seconds", o->seconds, "Length, s (default: the scenario's)");
      sub.add_option("--seed", o->seed, "Seed of every random draw (default 1)");
      sub.add_option("--output", o->output, "Output folder (created if missing)");
      sub.add_option("--profile", o->profile,
                     "IMU error profile, JSON (default: the thesis' ADIS16350; see "
                     "docs/simulation.md)");
      sub.add_flag("--no-errors", o->no_errors, "Ideal sensors: report the truth exactly");
      sub.add_option("--format", o->format, "Frame format of device.bin: thesis or armtrack")
          ->capture_default_str();
      sub.add_option("--mode", o->mode, "Encoding of device.bin: ascii or binary")
          ->capture_default_str();
      sub.add_option("--cable-model", o->cable_model,
                     "Hook-cable sensor: cs109av (the thesis' sensor, default) or foreign (another "
                     "sensor and cable: own ADC, play, rest-point walk, slips, drift, spikes; "
                     "drawn from --seed; docs/simulation.md)")
          ->capture_default_str();
      sub.add_flag("--list", o->list, "Print the scenario names, one a line, and exit");
      sub.footer(
          "Writes DIR/imu.csv (design.md IMU CSV, segment prefixes for several IMUs), "
          "truth.csv, truth.json,\nprofile.json, device.bin and, for arm scenarios, "
          "arm.json;\ntraining-session also plan.json and truth_trials.csv (the exercise engine on the true "
          "poses;\nre-score imu.csv with `armtrack train`).\n\n" +
          scenario_table());
      return [o] { return run_simulate(*o); };
    }};

}  // namespace
}  // namespace armtrack::app
