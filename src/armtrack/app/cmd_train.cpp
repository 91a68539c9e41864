// `armtrack train --input REC.csv --config arm.json --plan plan.json --output trials.csv
// [--seed S]`: re-scores a recorded session (offline/rescore.hpp) — the arm tracker and the
// exercise engine on the recording, one row per trial.
#include <cstdio>
#include <memory>
#include <optional>

#include "armtrack/app/command.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/offline/rescore.hpp"

namespace armtrack::app {
namespace {

struct TrainOptions {
  std::string input;
  std::string config;
  std::string plan;
  std::string output;
  std::optional<std::uint64_t> seed;
};

int run_train(const TrainOptions& o) {
  check_outputs({{"--output", o.output}}, {o.input, o.config, o.plan});
  offline::RescoreRun run;
  run.input = o.input;
  run.config = o.config;
  run.plan = o.plan;
  run.seed = o.seed;
  offline::RescoreHooks hooks;
  hooks.interrupted = interrupted;
  hooks.progress = [](int percent) { std::fprintf(stderr, "\rtrain: %3d%%", percent); };
  const offline::RescoreResult r = offline::rescore(run, hooks);
  std::fprintf(stderr, "\n");
  offline::write_trials_csv(o.output, r.trials);
  int successes = 0;
  for (const auto& t : r.trials) successes += t.success ? 1 : 0;
  std::fprintf(stderr,
               "calibrated at t = %.2f s; seed %llu; %zu trials (%d successes)%s%s; wrote %s\n",
               r.calibrated_at_s, static_cast<unsigned long long>(r.seed), r.trials.size(),
               successes, r.plan_complete ? "" : ", plan not complete at the end of the recording",
               r.mode == train::WorkspaceMode::kTableTop ? "; table_top mode (forearm IMU)" : "",
               o.output.c_str());
  return 0;
}

const Registration reg{
    "train", "Re-score a recorded training session: trials CSV from IMU data, arm.json and plan",
    [](CLI::App& sub) {
      auto o = std::make_shared<TrainOptions>();
      sub.add_option("--input", o->input,
                     "Recording (IMU CSV: upper_arm.*, forearm.*; forearm.* alone: table-top)")
          ->required();
      sub.add_option("--config", o->config, "arm.json of the session")->required();
      sub.add_option("--plan", o->plan, "Training plan JSON (docs/training.md)")->required();
      sub.add_option("--output", o->output, "Trials CSV to write (one row per trial)")->required();
      sub.add_option("--seed", o->seed,
                     "Engine seed (places the targets; default: arm.json's training.seed, else 1)");
      sub.footer(
          "Runs the arm tracker on the recording and the exercise engine on its poses, as the "
          "live pipeline does,\nand writes one row per trial: exercise, level, start_s, end_s, "
          "success, then the metrics\n(docs/training.md, \"Trials CSV\"). A session simulated by "
          "`armtrack simulate --scenario training-session`\nis re-scored with its imu.csv, "
          "arm.json (it records the seed) and plan.json.");
      return [o] { return run_train(*o); };
    }};

}  // namespace
}  // namespace armtrack::app
