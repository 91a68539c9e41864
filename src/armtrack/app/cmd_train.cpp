// `armtrack train --input REC.csv --config arm.json --plan plan.json --output trials.csv
// [--seed S] [--patient CODE [--db DB]]`: re-scores a recorded session (offline/rescore.hpp) —
// the arm tracker and the exercise engine on the recording, one row per trial; with --patient
// also one session with its trials in the session store.
#include <cstdio>
#include <memory>
#include <optional>

#include "armtrack/app/command.hpp"
#include "armtrack/app/progress.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/offline/rescore.hpp"
#include "armtrack/store/session_store.hpp"
#include "armtrack/train/plan.hpp"

namespace armtrack::app {
namespace {

struct TrainOptions {
  std::string input;
  std::string config;
  std::string plan;
  std::string output;
  std::optional<std::uint64_t> seed;
  std::string patient;
  std::string db;
};

/// One session of `patient` with the re-scored trials (the recording is its raw log).
std::int64_t store_session(store::SessionStore& db, const TrainOptions& o,
                           const offline::RescoreResult& r) {
  store::NewSession s;
  s.patient = o.patient;
  s.source = "train";
  s.plan_json = train::plan_to_json(train::read_plan(o.plan)).dump();
  s.seed = r.seed;
  s.workspace_mode = std::string(train::workspace_mode_name(r.mode));
  s.arm_config_json = read_text_file(o.config);
  s.raw_log = std::filesystem::absolute(o.input);
  s.log_format = store::LogFormat::kImuCsv;
  const std::int64_t id = db.begin_session(s);
  db.add_trials(id, r.trials);
  db.set_calibrated_at(id, r.calibrated_at_s);
  db.end_session(id, r.plan_complete ? "complete" : "stopped", train::kNaN,
                 store::file_sha256(o.input));
  return id;
}

int run_train(const TrainOptions& o) {
  check_outputs({{"--output", o.output}}, {o.input, o.config, o.plan});
  // The store first: an unknown patient or a bad database fails before the re-scoring.
  std::optional<store::SessionStore> db;
  if (!o.patient.empty()) {
    store::check_patient_code(o.patient);
    db.emplace(db_location(o.db));
    if (!db->find_patient(o.patient))
      throw InputError("no patient '" + o.patient + "' (add it with `armtrack patient add " +
                       o.patient + "`)");
  } else if (!o.db.empty()) {
    throw UsageError("--db needs --patient CODE");
  }
  offline::RescoreRun run;
  run.input = o.input;
  run.config = o.config;
  run.plan = o.plan;
  run.seed = o.seed;
  offline::RescoreHooks hooks;
  hooks.interrupted = interrupted;
  ProgressLine progress("train");
  hooks.progress = [&progress](int percent) { progress.percent(percent); };
  const offline::RescoreResult r = offline::rescore(run, hooks);
  progress.percent(100);
  offline::write_trials_csv(o.output, r.trials);
  int successes = 0;
  for (const auto& t : r.trials) successes += t.success ? 1 : 0;
  std::fprintf(stderr,
               "calibrated at t = %.2f s; seed %llu; %zu trials (%d successes)%s%s; wrote %s\n",
               r.calibrated_at_s, static_cast<unsigned long long>(r.seed), r.trials.size(),
               successes, r.plan_complete ? "" : ", plan not complete at the end of the recording",
               r.mode == train::WorkspaceMode::kTableTop ? "; table_top mode (forearm IMU)" : "",
               o.output.c_str());
  if (db) {
    const std::int64_t id = store_session(*db, o, r);
    std::fprintf(stderr, "patient %s: session %lld stored\n", o.patient.c_str(),
                 static_cast<long long>(id));
  }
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
      add_patient_option(sub, o->patient, o->db, "the session and its trials");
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
