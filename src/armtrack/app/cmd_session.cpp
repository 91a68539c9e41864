// `armtrack session list|show|export|rebuild`: the stored sessions (docs/store.md) — list them,
// show one with its trials, export its trials as the trials CSV (or JSON), rebuild its trials
// from its raw log.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/session_rebuild.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/atomic_file.hpp"
#include "armtrack/offline/rescore.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::app {
namespace {

struct SessionOptions {
  std::string db;
  std::string patient;
  std::int64_t id = 0;
  std::string format = "csv";
  std::string output;
};

nlohmann::json session_json(const store::SessionRecord& s) {
  nlohmann::json plan = nlohmann::json::parse(s.plan_json, nullptr, false);
  return {{"id", s.id},
          {"patient", s.patient},
          {"source", s.source},
          {"status", s.status},
          {"started_at", s.started_at},
          {"ended_at", s.ended_at.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.ended_at)},
          {"seed", s.seed},
          {"workspace_mode", s.workspace_mode},
          {"plan", plan},
          {"raw_log", s.raw_log.string()},
          {"raw_log_format", std::string(store::log_format_name(s.log_format))},
          {"raw_log_sha256",
           s.raw_log_sha256.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.raw_log_sha256)},
          {"live_session", s.live_session},
          {"calibrated_at_s", train::number_or_null(s.calibrated_at_s)},
          {"trials", s.trials},
          {"successes", s.successes}};
}

int run_list(const SessionOptions& o) {
  store::SessionStore db(db_location(o.db));
  std::optional<std::string> patient;
  if (!o.patient.empty()) {
    store::check_patient_code(o.patient);
    patient = o.patient;
  }
  std::printf("%6s  %-20s %-20s %-6s %-9s %6s %9s\n", "id", "patient", "started", "source",
              "status", "trials", "successes");
  for (const auto& s : db.sessions(patient))
    std::printf("%6lld  %-20s %-20s %-6s %-9s %6d %9d\n", static_cast<long long>(s.id),
                s.patient.c_str(), s.started_at.c_str(), s.source.c_str(), s.status.c_str(),
                s.trials, s.successes);
  return 0;
}

int run_show(const SessionOptions& o) {
  store::SessionStore db(db_location(o.db));
  const store::SessionRecord s = db.session(o.id);
  std::printf("session %lld of patient %s\n", static_cast<long long>(s.id), s.patient.c_str());
  std::printf("  source %s, status %s, started %s, ended %s\n", s.source.c_str(), s.status.c_str(),
              s.started_at.c_str(), s.ended_at.empty() ? "-" : s.ended_at.c_str());
  std::printf("  seed %llu, workspace %s, engine session %d of the run\n",
              static_cast<unsigned long long>(s.seed), s.workspace_mode.c_str(), s.live_session);
  std::printf("  raw log %s (%s), SHA-256 %s\n", s.raw_log.c_str(),
              std::string(store::log_format_name(s.log_format)).c_str(),
              s.raw_log_sha256.empty() ? "not yet computed" : s.raw_log_sha256.c_str());
  if (!std::isnan(s.calibrated_at_s)) std::printf("  calibrated at t = %.2f s\n", s.calibrated_at_s);
  std::printf("  plan %s\n", s.plan_json.c_str());
  const auto controls = db.controls(s.id);
  for (const auto& c : controls)
    std::printf("  control %s after t = %.3f s\n", c.action.c_str(), c.after_s);
  const auto trials = db.trials(s.id);
  std::printf("trials: %zu (%d successes)\n", trials.size(), s.successes);
  std::printf("%s", offline::trials_csv(trials).c_str());
  return 0;
}

int run_export(const SessionOptions& o) {
  if (o.format != "csv" && o.format != "json") throw UsageError("--format must be csv or json");
  store::SessionStore db(db_location(o.db));
  const store::SessionRecord s = db.session(o.id);
  const auto trials = db.trials(s.id);
  std::string text;
  if (o.format == "csv") {
    text = offline::trials_csv(trials);
  } else {
    nlohmann::json j = session_json(s);
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& t : trials) rows.push_back(t.to_json());
    j["trials"] = std::move(rows);
    j["trial_count"] = s.trials;
    text = j.dump(2) + "\n";
  }
  if (o.output.empty() || o.output == "-") {
    std::cout << text;
  } else {
    io::AtomicFile f(o.output);
    f.stream() << text;
    f.commit();
    std::fprintf(stderr, "session %lld: %zu trials -> %s\n", static_cast<long long>(s.id),
                 trials.size(), o.output.c_str());
  }
  return 0;
}

int run_rebuild(const SessionOptions& o) {
  store::SessionStore db(db_location(o.db));
  const store::SessionRecord s = db.session(o.id);
  const RebuiltSession r = rebuild_session(s, db.controls(s.id));
  db.replace_trials(s.id, r.trials, r.sha256);
  int successes = 0;
  for (const auto& t : r.trials) successes += t.success ? 1 : 0;
  std::fprintf(stderr, "session %lld rebuilt from its raw log: %zu trials (%d successes; %d before)\n",
               static_cast<long long>(s.id), r.trials.size(), successes, s.trials);
  return 0;
}

const Registration reg{
    "session", "Stored training sessions: list, show, export the trials (CSV/JSON), rebuild",
    [](CLI::App& sub) {
      auto o = std::make_shared<SessionOptions>();
      sub.require_subcommand(1);
      add_db_option(sub, o->db);
      auto* list = sub.add_subcommand("list", "List the sessions (of one patient: --patient)");
      list->add_option("--patient", o->patient, "Only this patient's sessions");
      add_db_option(*list, o->db);
      auto* show = sub.add_subcommand("show", "A session: its record, controls and trials");
      show->add_option("id", o->id, "Session id (session list)")->required();
      add_db_option(*show, o->db);
      auto* exp = sub.add_subcommand("export", "A session's trials as the trials CSV or as JSON");
      exp->add_option("id", o->id, "Session id")->required();
      exp->add_option("--format", o->format, "csv (the trials CSV of `armtrack train`) or json")
          ->capture_default_str();
      exp->add_option("--output", o->output, "File to write (default: standard output)");
      add_db_option(*exp, o->db);
      auto* rebuild = sub.add_subcommand(
          "rebuild", "Recreate a session's trials from its raw log (the source of truth)");
      rebuild->add_option("id", o->id, "Session id")->required();
      add_db_option(*rebuild, o->db);
      rebuild->footer(
          "A live session's .atlog is replayed through the live pose chain and the exercise "
          "engine with the\nsession's plan, seed and the patient's controls; an offline session's "
          "IMU CSV is re-scored as\n`armtrack train` does. The raw log's SHA-256 must match the "
          "stored one; the trials are replaced\nin one transaction.");
      return [o, list, show, exp, rebuild] {
        if (list->parsed()) return run_list(*o);
        if (show->parsed()) return run_show(*o);
        if (exp->parsed()) return run_export(*o);
        if (rebuild->parsed()) return run_rebuild(*o);
        throw UsageError("give list, show, export or rebuild");
      };
    }};

}  // namespace
}  // namespace armtrack::app
