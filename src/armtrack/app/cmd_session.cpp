// `armtrack session list|show|export|rebuild`: the stored sessions (docs/store.md) — list them,
// show one with its trials, export it (trials CSV/JSON, BVH, OpenSim .mot/.sto, an HTML report;
// docs/exports.md), rebuild its trials from its raw log.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/session_rebuild.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/io/atomic_file.hpp"
#include "armtrack/offline/motion_export.hpp"
#include "armtrack/offline/rescore.hpp"
#include "armtrack/offline/session_replay.hpp"
#include "armtrack/offline/session_report.hpp"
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

constexpr const char* kExportFormats = "csv, json, bvh, mot, sto or html";

int run_export(const SessionOptions& o) {
  const std::string& fmt = o.format;
  if (fmt != "csv" && fmt != "json" && fmt != "bvh" && fmt != "mot" && fmt != "sto" &&
      fmt != "html")
    throw UsageError(std::string("--format must be ") + kExportFormats);
  const bool to_stdout = o.output.empty() || o.output == "-";
  if (!to_stdout) check_outputs({{"--output", o.output}}, {db_location(o.db)});
  store::SessionStore db(db_location(o.db));
  const store::SessionRecord s = db.session(o.id);
  if (!to_stdout) check_outputs({{"--output", o.output}}, {s.raw_log});
  const auto trials = db.trials(s.id);
  std::string text;
  std::string what = std::to_string(trials.size()) + " trials";
  if (fmt == "csv") {
    text = offline::trials_csv(trials);
  } else if (fmt == "json") {
    nlohmann::json j = session_json(s);
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& t : trials) rows.push_back(t.to_json());
    j["trials"] = std::move(rows);
    j["trial_count"] = s.trials;
    j["arm_config"] = nlohmann::json::parse(s.arm_config_json, nullptr, false);
    text = j.dump(2) + "\n";
  } else if (fmt == "html") {
    offline::SessionReportInput in{s, trials, db.notes(s.patient), nullptr, ""};
    try {
      in.replay = std::make_shared<const offline::SessionReplay>(offline::replay_session(s));
    } catch (const offline::ReplayError& e) {
      in.replay_error = e.what();
      std::fprintf(stderr, "armtrack session export: %s (the report has no elbow plot)\n", e.what());
    }
    text = offline::session_report_html(in);
  } else {  // the arm's motion, from the raw log through the tracker
    const offline::SessionReplay r = offline::replay_session(s);
    text = fmt == "bvh" ? offline::bvh_text(r) : fmt == "mot" ? offline::mot_text(r) : offline::sto_text(r);
    what = std::to_string(r.frames.size()) + " poses";
  }
  if (to_stdout) {
    std::cout << text;
  } else {
    io::AtomicFile f(o.output);
    f.stream() << text;
    f.commit();
    std::fprintf(stderr, "session %lld: %s -> %s\n", static_cast<long long>(s.id), what.c_str(),
                 o.output.c_str());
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
    "session", "Stored training sessions: list, show, export (CSV/JSON/BVH/OpenSim/HTML), rebuild",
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
      auto* exp = sub.add_subcommand(
          "export", "A session as the trials CSV/JSON, the arm's motion (BVH, OpenSim) or a report");
      exp->add_option("id", o->id, "Session id")->required();
      exp->add_option("--format", o->format,
                      "csv (the trials CSV of `armtrack train`), json (the record and trials), "
                      "bvh (Blender), mot (OpenSim joint angles), sto (OpenSim IMU orientations) "
                      "or html (a printable one-page report)")
          ->capture_default_str();
      exp->footer(
          "bvh, mot and sto replay the raw log through the tracker (its SHA-256 must match the "
          "stored one);\nconventions and how to open them: docs/exports.md.");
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
