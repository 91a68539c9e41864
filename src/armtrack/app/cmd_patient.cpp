// `armtrack patient add|list|show|note|plan`: the patients of the session store (docs/store.md)
// — pseudonymous codes only; side, arm lengths, device and calibration file; per patient the
// sessions, the progress per exercise, the therapist's notes and the prescribed next plan.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/arm/arm_config.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/store/session_store.hpp"
#include "armtrack/train/plan.hpp"

namespace armtrack::app {
namespace {

struct PatientOptions {
  std::string db;
  store::Patient patient;
  std::string code;
  std::string note;
  std::string author = "therapist";
  std::optional<std::int64_t> note_session;
  std::string plan;
};

std::string number(double v, const char* format = "%.3f") {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string or_dash(const std::string& s) {
  return s.empty() ? "-" : s;
}

int run_add(PatientOptions& o) {
  store::Patient& p = o.patient;
  store::check_patient_code(p.code);
  if (!p.arm_config_file.empty()) {
    const arm::ArmConfig c = arm::read_arm_config(p.arm_config_file);
    if (std::isnan(p.upper_arm_length_m)) p.upper_arm_length_m = c.upper_arm.length_m;
    if (std::isnan(p.forearm_length_m)) p.forearm_length_m = c.forearm.length_m;
  }
  store::SessionStore db(db_location(o.db));
  db.add_patient(p);
  std::printf("patient %s added\n", p.code.c_str());
  return 0;
}

int run_list(const PatientOptions& o) {
  store::SessionStore db(db_location(o.db));
  std::printf("%-20s %-5s %9s %9s %-20s %s\n", "code", "side", "upper_m", "forearm_m", "created",
              "device");
  for (const store::Patient& p : db.patients())
    std::printf("%-20s %-5s %9s %9s %-20s %s\n", p.code.c_str(), p.side.c_str(),
                number(p.upper_arm_length_m).c_str(), number(p.forearm_length_m).c_str(),
                p.created_at.c_str(), or_dash(p.device).c_str());
  return 0;
}

int run_show(const PatientOptions& o) {
  store::SessionStore db(db_location(o.db));
  store::check_patient_code(o.code);
  const auto p = db.find_patient(o.code);
  if (!p) throw InputError("no patient '" + o.code + "'");
  std::printf("patient %s\n  side %s, upper arm %s m, forearm %s m\n  device %s\n"
              "  calibration %s\n  arm config %s\n  created %s\n",
              p->code.c_str(), p->side.c_str(), number(p->upper_arm_length_m).c_str(),
              number(p->forearm_length_m).c_str(), or_dash(p->device).c_str(),
              or_dash(p->calibration_file).c_str(), or_dash(p->arm_config_file).c_str(),
              p->created_at.c_str());
  const auto sessions = db.sessions(o.code);
  std::printf("sessions: %zu\n", sessions.size());
  for (const auto& s : sessions)
    std::printf("  %6lld  %-20s %-6s %-9s %3d trials, %3d successes\n",
                static_cast<long long>(s.id), s.started_at.c_str(), s.source.c_str(),
                s.status.c_str(), s.trials, s.successes);
  // The progress: a few telling metrics per session and exercise (all of them: session export).
  const auto& cols = train::metric_columns();
  auto col = [&](std::string_view name) {
    return static_cast<std::size_t>(
        std::find_if(cols.begin(), cols.end(), [&](const auto& c) { return c.name == name; }) -
        cols.begin());
  };
  const std::size_t mt = col("movement_time_s"), sp = col("sparc"), ee = col("endpoint_error_m"),
                    rom = col("rom_deg");
  std::printf("progress:\n  %6s  %-16s %6s %9s %7s %8s %7s %10s %7s\n", "session", "exercise",
              "trials", "successes", "levels", "time_s", "sparc", "endpoint_m", "rom_deg");
  for (const store::ProgressRow& r : db.progress(o.code)) {
    const std::string levels = std::to_string(r.min_level) + "-" + std::to_string(r.max_level);
    std::printf("  %6lld  %-16s %6d %9d %7s %8s %7s %10s %7s\n", static_cast<long long>(r.session),
                r.exercise.c_str(), r.trials, r.successes, levels.c_str(),
                number(r.metric_means[mt], "%.2f").c_str(), number(r.metric_means[sp], "%.2f").c_str(),
                number(r.metric_means[ee], "%.4f").c_str(),
                number(r.metric_means[rom], "%.1f").c_str());
  }
  const auto notes = db.notes(o.code);
  std::printf("notes: %zu\n", notes.size());
  for (const store::Note& n : notes)
    std::printf("  %s %s%s: %s\n", n.created_at.c_str(), n.author.c_str(),
                n.session ? (" (session " + std::to_string(*n.session) + ")").c_str() : "",
                n.text.c_str());
  return 0;
}

int run_note(const PatientOptions& o) {
  store::SessionStore db(db_location(o.db));
  store::check_patient_code(o.code);
  db.add_note(o.code, o.author, o.note, o.note_session);
  std::printf("note added to patient %s\n", o.code.c_str());
  return 0;
}

int run_plan(const PatientOptions& o) {
  store::check_patient_code(o.code);
  // Checked as serve/demo will read it; stored as plan_to_json writes it.
  const std::string json = train::plan_to_json(train::read_plan(o.plan)).dump();
  store::SessionStore db(db_location(o.db));
  if (!db.find_patient(o.code))
    throw InputError("no patient '" + o.code + "' (add it with `armtrack patient add " + o.code +
                     "`)");
  const std::int64_t id = db.prescribe_plan(o.code, json, o.author);
  std::printf("plan %lld prescribed for patient %s: the next `serve`/`demo --patient %s` starts "
              "with it\n",
              static_cast<long long>(id), o.code.c_str(), o.code.c_str());
  return 0;
}

const Registration reg{
    "patient",
    "Patients of the session store: add, list, show (sessions, progress, notes), note, plan",
    [](CLI::App& sub) {
      auto o = std::make_shared<PatientOptions>();
      sub.require_subcommand(1);
      add_db_option(sub, o->db);
      auto* add = sub.add_subcommand("add", "Add a patient (a pseudonymous code, no name)");
      add->add_option("code", o->patient.code, "Patient code: letters, digits, - and _")
          ->required();
      add->add_option("--side", o->patient.side, "Side of the prosthesis: left or right")
          ->capture_default_str();
      add->add_option("--upper-arm", o->patient.upper_arm_length_m, "Upper-arm length, m");
      add->add_option("--forearm", o->patient.forearm_length_m, "Forearm length (elbow to hook), m");
      add->add_option("--device", o->patient.device, "The patient's sensor board (port or name)");
      add->add_option("--calibration", o->patient.calibration_file,
                      "Calibration file of the board (a reference, not copied)");
      add->add_option("--arm-config", o->patient.arm_config_file,
                      "The patient's arm.json (a reference; gives the lengths not given)");
      add_db_option(*add, o->db);
      auto* list = sub.add_subcommand("list", "List the patients");
      add_db_option(*list, o->db);
      auto* show = sub.add_subcommand("show", "A patient's details, sessions, progress and notes");
      show->add_option("code", o->code, "Patient code")->required();
      add_db_option(*show, o->db);
      auto* note = sub.add_subcommand("note", "Add a therapist's note to a patient");
      note->add_option("code", o->code, "Patient code")->required();
      note->add_option("text", o->note, "The note")->required();
      note->add_option("--author", o->author, "Who writes it")->capture_default_str();
      note->add_option("--session", o->note_session, "The session it is about");
      add_db_option(*note, o->db);
      auto* plan = sub.add_subcommand(
          "plan", "Prescribe the plan of a patient's next session (serve/demo --patient pick it up)");
      plan->add_option("code", o->code, "Patient code")->required();
      plan->add_option("--plan", o->plan, "Training plan JSON (docs/training.md, \"Plan\")")
          ->required();
      plan->add_option("--author", o->author, "Who prescribes it")->capture_default_str();
      add_db_option(*plan, o->db);
      return [o, add, list, show, note, plan] {
        if (plan->parsed()) return run_plan(*o);
        if (add->parsed()) return run_add(*o);
        if (list->parsed()) return run_list(*o);
        if (show->parsed()) return run_show(*o);
        if (note->parsed()) return run_note(*o);
        throw UsageError("give add, list, show, note or plan");
      };
    }};

}  // namespace
}  // namespace armtrack::app
