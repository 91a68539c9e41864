#include "armtrack/sync/offer.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "armtrack/core/error.hpp"

namespace armtrack::sync {
namespace {

using nlohmann::json;

json num(double v) {
  return train::number_or_null(v);
}

double real(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return train::kNaN;
  if (!it->is_number()) throw InputError(std::string("offer: '") + key + "' must be a number");
  return it->get<double>();
}

std::string text(const json& j, const char* key, std::size_t max = 1 << 20) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "";
  if (!it->is_string()) throw InputError(std::string("offer: '") + key + "' must be a string");
  auto s = it->get<std::string>();
  if (s.size() > max) throw InputError(std::string("offer: '") + key + "' is too long");
  return s;
}

std::int64_t integer(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number_integer())
    throw InputError(std::string("offer: '") + key + "' must be an integer");
  return it->get<std::int64_t>();
}

json trial_json(const train::TrialResult& t) {
  return t.to_json();
}

train::TrialResult trial_from(const json& j) {
  if (!j.is_object()) throw InputError("offer: a trial must be an object");
  train::TrialResult t;
  t.trial = static_cast<int>(integer(j, "trial"));
  const auto kind = train::exercise_from_name(text(j, "exercise", 64));
  if (!kind) throw InputError("offer: trial " + std::to_string(t.trial) + ": unknown exercise");
  t.exercise = *kind;
  t.level = static_cast<int>(integer(j, "level"));
  if (const std::string mv = text(j, "movement", 64); !mv.empty()) {
    t.movement = train::movement_from_name(mv);
    if (!t.movement) throw InputError("offer: trial " + std::to_string(t.trial) + ": unknown movement");
  }
  t.start_s = real(j, "start_s");
  t.end_s = real(j, "end_s");
  if (!j.contains("success") || !j["success"].is_boolean())
    throw InputError("offer: trial " + std::to_string(t.trial) + ": 'success' must be true or false");
  t.success = j["success"].get<bool>();
  const std::string outcome = text(j, "outcome", 64);
  bool known = false;
  using train::Outcome;
  for (const Outcome o : {Outcome::kSuccess, Outcome::kTimeout, Outcome::kDrop, Outcome::kAborted,
                          Outcome::kSkipped})
    if (train::outcome_name(o) == outcome) {
      t.outcome = o;
      known = true;
    }
  if (!known) throw InputError("offer: trial " + std::to_string(t.trial) + ": unknown outcome");
  for (const auto& m : train::metric_columns()) t.*(m.member) = real(j, std::string(m.name).c_str());
  return t;
}

}  // namespace

bool is_sha256_hex(const std::string& s) {
  if (s.size() != 64) return false;
  for (const char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

Offer make_offer(store::SessionStore& store, const store::SessionRecord& s, bool check_sha256) {
  Offer o;
  const auto patient = store.find_patient(s.patient);
  if (!patient) throw InputError("no patient '" + s.patient + "'");
  o.patient.code = patient->code;
  o.patient.side = patient->side;
  o.patient.upper_arm_length_m = patient->upper_arm_length_m;
  o.patient.forearm_length_m = patient->forearm_length_m;
  o.session = s;
  o.session.raw_log.clear();
  o.session.calibration = std::filesystem::path(s.calibration).filename().string();
  o.trials = store.trials(s.id);
  o.controls = store.controls(s.id);
  o.sha256 = s.raw_log_sha256;
  std::error_code ec;
  const auto size = std::filesystem::file_size(s.raw_log, ec);
  if (ec)
    throw InputError("session " + std::to_string(s.id) + ": raw log " + s.raw_log.string() +
                     " is missing (" + ec.message() + ")");
  o.log_bytes = static_cast<std::int64_t>(size);
  if (check_sha256) {
    const std::string now = store::file_sha256(s.raw_log);
    if (now != s.raw_log_sha256)
      throw InputError("session " + std::to_string(s.id) + ": raw log " + s.raw_log.string() +
                       " changed since the session ended (SHA-256 " + now + ", stored " +
                       s.raw_log_sha256 + ")");
  }
  return o;
}

std::string offer_to_json(const Offer& o) {
  const auto& s = o.session;
  json trials = json::array();
  for (const auto& t : o.trials) trials.push_back(trial_json(t));
  json controls = json::array();
  for (const auto& c : o.controls) controls.push_back({{"after_s", num(c.after_s)}, {"action", c.action}});
  const json j{
      {"patient",
       {{"code", o.patient.code},
        {"side", o.patient.side},
        {"upper_arm_length_m", num(o.patient.upper_arm_length_m)},
        {"forearm_length_m", num(o.patient.forearm_length_m)}}},
      {"session",
       {{"source", s.source},
        {"status", s.status},
        {"started_at", s.started_at},
        {"ended_at", s.ended_at},
        {"plan_json", s.plan_json},
        {"seed", s.seed},
        {"workspace_mode", s.workspace_mode},
        {"arm_config_json", s.arm_config_json},
        {"live_session", s.live_session},
        {"log_from_s", num(s.log_from_s)},
        {"log_to_s", num(s.log_to_s)},
        {"calibrated_at_s", num(s.calibrated_at_s)},
        {"calibration", s.calibration},
        {"notes", s.notes}}},
      {"trials", std::move(trials)},
      {"controls", std::move(controls)},
      {"raw_log",
       {{"sha256", o.sha256},
        {"bytes", o.log_bytes},
        {"format", std::string(store::log_format_name(s.log_format))}}}};
  return j.dump();
}

Offer offer_from_json(const std::string& body) {
  const json j = json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError("offer: not a JSON object");
  for (const char* part : {"patient", "session", "raw_log"})
    if (!j.contains(part) || !j[part].is_object())
      throw InputError(std::string("offer: '") + part + "' missing");
  Offer o;
  const json& p = j["patient"];
  o.patient.code = text(p, "code", 64);
  store::check_patient_code(o.patient.code);
  o.patient.side = text(p, "side", 8);
  if (o.patient.side != "left" && o.patient.side != "right")
    throw InputError("offer: side must be left or right");
  o.patient.upper_arm_length_m = real(p, "upper_arm_length_m");
  o.patient.forearm_length_m = real(p, "forearm_length_m");
  const json& s = j["session"];
  auto& r = o.session;
  r.patient = o.patient.code;
  r.source = text(s, "source", 32);
  if (r.source.empty()) throw InputError("offer: session source missing");
  r.status = text(s, "status", 16);
  if (r.status != "complete" && r.status != "stopped" && r.status != "restarted")
    throw InputError("offer: a finished session's status is complete, stopped or restarted (got '" +
                     r.status + "')");
  r.started_at = text(s, "started_at", 64);
  if (r.started_at.empty()) throw InputError("offer: session started_at missing");
  r.ended_at = text(s, "ended_at", 64);
  r.plan_json = text(s, "plan_json");
  if (!s.contains("seed") || !s["seed"].is_number_unsigned())
    throw InputError("offer: 'seed' must be a non-negative integer");
  r.seed = s["seed"].get<std::uint64_t>();
  r.workspace_mode = text(s, "workspace_mode", 32);
  r.arm_config_json = text(s, "arm_config_json");
  r.live_session = static_cast<int>(integer(s, "live_session"));
  r.log_from_s = real(s, "log_from_s");
  r.log_to_s = real(s, "log_to_s");
  r.calibrated_at_s = real(s, "calibrated_at_s");
  r.calibration = std::filesystem::path(text(s, "calibration", 255)).filename().string();
  r.notes = text(s, "notes", 1 << 16);
  const json& log = j["raw_log"];
  o.sha256 = text(log, "sha256", 64);
  if (!is_sha256_hex(o.sha256)) throw InputError("offer: raw_log.sha256 must be 64 lower-case hex digits");
  o.log_bytes = integer(log, "bytes");
  if (o.log_bytes <= 0) throw InputError("offer: raw_log.bytes must be positive");
  const std::string format = text(log, "format", 16);
  if (format == "atlog") r.log_format = store::LogFormat::kAtlog;
  else if (format == "imu_csv") r.log_format = store::LogFormat::kImuCsv;
  else throw InputError("offer: raw_log.format must be atlog or imu_csv");
  r.raw_log_sha256 = o.sha256;
  if (j.contains("trials")) {
    if (!j["trials"].is_array()) throw InputError("offer: 'trials' must be an array");
    for (const json& t : j["trials"]) o.trials.push_back(trial_from(t));
  }
  if (j.contains("controls")) {
    if (!j["controls"].is_array()) throw InputError("offer: 'controls' must be an array");
    for (const json& c : j["controls"]) {
      if (!c.is_object()) throw InputError("offer: a control must be an object");
      const std::string action = text(c, "action", 16);
      if (action != "pause" && action != "resume" && action != "next")
        throw InputError("offer: a control is pause, resume or next");
      o.controls.push_back({real(c, "after_s"), action});
    }
  }
  return o;
}

std::string origin_key(const Offer& o) {
  return o.sha256 + "/" + std::to_string(o.session.live_session) + "/" + o.session.started_at;
}

}  // namespace armtrack::sync
