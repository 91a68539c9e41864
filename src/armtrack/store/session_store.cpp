#include "armtrack/store/session_store.hpp"

#include <openssl/evp.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/store/schema.hpp"

namespace armtrack::store {
namespace {

using train::TrialResult;

/// The metric columns, in the trials table's (and the trials CSV's) order.
const std::vector<train::MetricColumn>& kMetrics = train::metric_columns();
const std::size_t kTrialColumns = 9 + kMetrics.size();

Value text_or_null(const std::string& s) {
  return s.empty() ? Value{} : Value{s};
}

train::Outcome outcome_from_name(const std::string& name) {
  using train::Outcome;
  for (const Outcome o : {Outcome::kSuccess, Outcome::kTimeout, Outcome::kDrop, Outcome::kAborted,
                          Outcome::kSkipped})
    if (train::outcome_name(o) == name) return o;
  throw InputError("trials: unknown outcome '" + name + "'");
}

const std::string kTrialSelect = [] {
  std::string s = "trial, exercise, level, movement, start_s, end_s, success, outcome";
  for (const auto& m : kMetrics) s += ", " + std::string(m.name);
  return s;
}();

const std::string kTrialInsertHead = "INSERT INTO trials (session_id, " + kTrialSelect + ") VALUES ";
const std::string kTrialPlaceholders = [] {
  std::string s = "(?";
  for (std::size_t i = 1; i < kTrialColumns; ++i) s += ", ?";
  return s + ")";
}();

void append_trial_values(std::vector<Value>& v, std::int64_t session, const TrialResult& t) {
  v.emplace_back(session);
  v.emplace_back(std::int64_t{t.trial});
  v.emplace_back(std::string(train::exercise_name(t.exercise)));
  v.emplace_back(std::int64_t{t.level});
  v.push_back(t.movement ? Value{std::string(train::movement_name(*t.movement))} : Value{});
  v.emplace_back(t.start_s);
  v.emplace_back(t.end_s);
  v.emplace_back(std::int64_t{t.success ? 1 : 0});
  v.emplace_back(std::string(train::outcome_name(t.outcome)));
  for (const auto& m : kMetrics) v.emplace_back(t.*(m.member));
}

TrialResult trial_from_row(const Row& r) {
  TrialResult t;
  t.trial = static_cast<int>(r.integer(0));
  const std::string exercise = r.text(1);
  const auto kind = train::exercise_from_name(exercise);
  if (!kind) throw InputError("trials: unknown exercise '" + exercise + "'");
  t.exercise = *kind;
  t.level = static_cast<int>(r.integer(2));
  if (const auto mv = r.opt_text(3)) {
    t.movement = train::movement_from_name(*mv);
    if (!t.movement) throw InputError("trials: unknown movement '" + *mv + "'");
  }
  t.start_s = r.real(4);
  t.end_s = r.real(5);
  t.success = r.integer(6) != 0;
  t.outcome = outcome_from_name(r.text(7));
  for (std::size_t i = 0; i < kMetrics.size(); ++i) t.*(kMetrics[i].member) = r.real(8 + i);
  return t;
}

const char* const kSessionSelect =
    "SELECT s.id, p.code, s.source, s.status, s.started_at, s.ended_at, s.plan_json, s.seed, "
    "s.workspace_mode, s.arm_config_json, s.raw_log, s.raw_log_format, s.raw_log_sha256, "
    "s.live_session, s.log_from_s, s.log_to_s, s.calibrated_at_s, s.calibration, s.notes, "
    "(SELECT COUNT(*) FROM trials t WHERE t.session_id = s.id), "
    "(SELECT COUNT(*) FROM trials t WHERE t.session_id = s.id AND t.success = 1) "
    "FROM sessions s JOIN patients p ON p.id = s.patient_id ";

SessionRecord session_from_row(const Row& r) {
  SessionRecord s;
  s.id = r.integer(0);
  s.patient = r.text(1);
  s.source = r.text(2);
  s.status = r.text(3);
  s.started_at = r.text(4);
  s.ended_at = r.text(5);
  s.plan_json = r.text(6);
  s.seed = static_cast<std::uint64_t>(r.integer(7));
  s.workspace_mode = r.text(8);
  s.arm_config_json = r.text(9);
  s.raw_log = r.text(10);
  s.log_format = r.text(11) == "imu_csv" ? LogFormat::kImuCsv : LogFormat::kAtlog;
  s.raw_log_sha256 = r.text(12);
  s.live_session = static_cast<int>(r.integer(13));
  s.log_from_s = r.real(14);
  s.log_to_s = r.real(15);
  s.calibrated_at_s = r.real(16);
  s.calibration = r.text(17);
  s.notes = r.text(18);
  s.trials = static_cast<int>(r.integer(19));
  s.successes = static_cast<int>(r.integer(20));
  return s;
}

/// Recomputes one session's per-exercise summary from its trials (after every write of them).
const std::string kSummarySql = [] {
  std::string cols, means;
  for (const auto& m : kMetrics) {
    cols += ", " + std::string(m.name);
    // SUM/COUNT, not AVG: PostgreSQL's float AVG also sums squares, which overflow for
    // values a mean does not (NULL where no trial has the metric, in both dialects).
    means += ", SUM(" + std::string(m.name) + ") / COUNT(" + std::string(m.name) + ")";
  }
  return "INSERT INTO session_exercises (session_id, exercise, trials, successes, min_level, "
         "max_level" +
         cols + ") SELECT session_id, exercise, COUNT(*), SUM(success), MIN(level), MAX(level)" +
         means + " FROM trials WHERE session_id = ? GROUP BY session_id, exercise";
}();

/// The progress of one patient: the summaries of its sessions, oldest first.
const std::string kProgressSql = [] {
  std::string s =
      "SELECT s.id, s.started_at, e.exercise, e.trials, e.successes, e.min_level, e.max_level";
  for (const auto& m : kMetrics) s += ", e." + std::string(m.name);
  s +=
      " FROM sessions s JOIN session_exercises e ON e.session_id = s.id WHERE s.patient_id = ? "
      "ORDER BY s.started_at, s.id, e.exercise";
  return s;
}();


}  // namespace

namespace {
/// 1..64 letters, digits, '-', '_' and the characters of `extra`; UsageError naming `what`.
void check_name(const std::string& s, const std::string& what, std::string_view extra,
                const std::string& rule) {
  if (s.empty() || s.size() > 64)
    throw UsageError(what + " must have 1..64 characters (got " + std::to_string(s.size()) + ")");
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || extra.find(c) != std::string_view::npos;
    if (!ok) throw UsageError(what + " may hold only " + rule);
  }
}
}  // namespace

void check_patient_code(const std::string& code) {
  check_name(code, "a patient code", "", "letters, digits, '-' and '_' (a pseudonym, not a name)");
}

void check_token_label(const std::string& label) {
  check_name(label, "a token label", ".@", "letters, digits, '-', '_', '.' and '@'");
}

std::string_view log_format_name(LogFormat f) {
  return f == LogFormat::kImuCsv ? "imu_csv" : "atlog";
}

SessionStore::SessionStore(const std::string& location) : SessionStore(open_database(location)) {}

SessionStore::SessionStore(std::unique_ptr<Database> db) : db_(std::move(db)) {
  migrate(*db_);
}

SessionStore::~SessionStore() = default;

std::int64_t SessionStore::patient_id(const std::string& code) {
  const auto rows = db_->query("SELECT id FROM patients WHERE code = ?", {code});
  if (rows.empty())
    throw InputError("no patient '" + code + "' (add it with `armtrack patient add " + code + "`)");
  return rows[0].integer(0);
}

void SessionStore::add_patient(Patient p) {
  check_patient_code(p.code);
  if (p.side != "left" && p.side != "right")
    throw UsageError("the side must be left or right (got '" + p.side + "')");
  for (const double len : {p.upper_arm_length_m, p.forearm_length_m})
    if (!std::isnan(len) && !(len > 0.05 && len < 1.0))
      throw UsageError("arm lengths are in metres and must be in 0.05..1 (got " +
                       std::to_string(len) + ")");
  if (p.created_at.empty()) p.created_at = utc_timestamp();
  Transaction tx(*db_);
  if (!db_->query("SELECT 1 FROM patients WHERE code = ?", {p.code}).empty())
    throw InputError("patient '" + p.code + "' exists already");
  db_->exec(
      "INSERT INTO patients (code, side, upper_arm_length_m, forearm_length_m, device, "
      "calibration_file, arm_config_file, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
      {p.code, p.side, p.upper_arm_length_m, p.forearm_length_m, text_or_null(p.device),
       text_or_null(p.calibration_file), text_or_null(p.arm_config_file), p.created_at});
  tx.commit();
}

namespace {
const char* const kPatientSelect =
    "SELECT code, side, upper_arm_length_m, forearm_length_m, device, calibration_file, "
    "arm_config_file, created_at FROM patients ";
Patient patient_from_row(const Row& r) {
  Patient p;
  p.code = r.text(0);
  p.side = r.text(1);
  p.upper_arm_length_m = r.real(2);
  p.forearm_length_m = r.real(3);
  p.device = r.text(4);
  p.calibration_file = r.text(5);
  p.arm_config_file = r.text(6);
  p.created_at = r.text(7);
  return p;
}
}  // namespace

std::optional<Patient> SessionStore::find_patient(const std::string& code) {
  const auto rows = db_->query(std::string(kPatientSelect) + "WHERE code = ?", {code});
  if (rows.empty()) return std::nullopt;
  return patient_from_row(rows[0]);
}

std::vector<Patient> SessionStore::patients() {
  std::vector<Patient> out;
  for (const Row& r : db_->query(std::string(kPatientSelect) + "ORDER BY code"))
    out.push_back(patient_from_row(r));
  return out;
}

std::int64_t SessionStore::begin_session(const NewSession& s) {
  Transaction tx(*db_);
  const std::int64_t patient = patient_id(s.patient);
  const auto rows = db_->query(
      "INSERT INTO sessions (patient_id, source, status, started_at, plan_json, seed, "
      "workspace_mode, arm_config_json, raw_log, raw_log_format, live_session, log_from_s, "
      "calibration) VALUES (?, ?, 'running', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING id",
      {patient, s.source, s.started_at.empty() ? utc_timestamp() : s.started_at, s.plan_json,
       static_cast<std::int64_t>(s.seed), s.workspace_mode, s.arm_config_json, s.raw_log.string(),
       std::string(log_format_name(s.log_format)), std::int64_t{s.live_session}, s.log_from_s,
       text_or_null(s.calibration)});
  tx.commit();
  return rows.at(0).integer(0);
}

void SessionStore::insert_trials(std::int64_t session, const std::vector<TrialResult>& trials) {
  // Multi-row INSERTs of up to 100 trials (both dialects' syntax; well inside their parameter
  // limits).
  constexpr std::size_t kChunk = 100;
  std::vector<Value> values;
  for (std::size_t begin = 0; begin < trials.size(); begin += kChunk) {
    const std::size_t end = std::min(trials.size(), begin + kChunk);
    std::string sql = kTrialInsertHead;
    values.clear();
    for (std::size_t i = begin; i < end; ++i) {
      if (i > begin) sql += ", ";
      sql += kTrialPlaceholders;
      append_trial_values(values, session, trials[i]);
    }
    db_->exec(sql, values);
  }
  db_->exec("DELETE FROM session_exercises WHERE session_id = ?", {session});
  db_->exec(kSummarySql, {session});
}

void SessionStore::add_trial(std::int64_t session, const TrialResult& trial) {
  add_trials(session, {trial});
}

void SessionStore::add_trials(std::int64_t session, const std::vector<TrialResult>& trials) {
  Transaction tx(*db_);
  insert_trials(session, trials);
  tx.commit();
}

void SessionStore::add_control(std::int64_t session, const SessionControl& c) {
  Transaction tx(*db_);
  const auto rows =
      db_->query("SELECT COUNT(*) FROM session_controls WHERE session_id = ?", {session});
  db_->exec("INSERT INTO session_controls (session_id, seq, after_s, action) VALUES (?, ?, ?, ?)",
            {session, rows.at(0).integer(0) + 1, c.after_s, c.action});
  tx.commit();
}

void SessionStore::set_calibrated_at(std::int64_t session, double t_s) {
  db_->exec("UPDATE sessions SET calibrated_at_s = ? WHERE id = ?", {t_s, session});
}

void SessionStore::end_session(std::int64_t session, const std::string& status, double log_to_s,
                               const std::string& sha256) {
  if (status != "complete" && status != "stopped" && status != "restarted")
    throw UsageError("a session ends complete, stopped or restarted (got '" + status + "')");
  db_->exec(
      "UPDATE sessions SET status = ?, ended_at = ?, log_to_s = ?, raw_log_sha256 = ? WHERE id = ?",
      {status, utc_timestamp(), log_to_s, text_or_null(sha256), session});
}

void SessionStore::set_raw_log_sha256(std::int64_t session, const std::string& sha256) {
  db_->exec("UPDATE sessions SET raw_log_sha256 = ? WHERE id = ?", {text_or_null(sha256), session});
}

void SessionStore::replace_trials(std::int64_t session, const std::vector<TrialResult>& trials,
                                  const std::string& sha256) {
  Transaction tx(*db_);
  db_->exec("DELETE FROM trials WHERE session_id = ?", {session});
  insert_trials(session, trials);  // and the summary
  db_->exec("UPDATE sessions SET raw_log_sha256 = ? WHERE id = ?", {text_or_null(sha256), session});
  tx.commit();
}

std::vector<SessionRecord> SessionStore::sessions(const std::optional<std::string>& patient) {
  std::vector<Row> rows;
  if (patient) {
    const std::int64_t id = patient_id(*patient);
    rows = db_->query(std::string(kSessionSelect) + "WHERE s.patient_id = ? ORDER BY s.started_at, s.id",
                      {id});
  } else {
    rows = db_->query(std::string(kSessionSelect) + "ORDER BY s.started_at, s.id");
  }
  std::vector<SessionRecord> out;
  out.reserve(rows.size());
  for (const Row& r : rows) out.push_back(session_from_row(r));
  return out;
}

SessionRecord SessionStore::session(std::int64_t id) {
  const auto rows = db_->query(std::string(kSessionSelect) + "WHERE s.id = ?", {id});
  if (rows.empty()) throw InputError("no session " + std::to_string(id));
  return session_from_row(rows[0]);
}

std::vector<TrialResult> SessionStore::trials(std::int64_t session) {
  std::vector<TrialResult> out;
  for (const Row& r : db_->query("SELECT " + kTrialSelect +
                                     " FROM trials WHERE session_id = ? ORDER BY trial",
                                 {session}))
    out.push_back(trial_from_row(r));
  return out;
}

std::vector<SessionControl> SessionStore::controls(std::int64_t session) {
  std::vector<SessionControl> out;
  for (const Row& r : db_->query(
           "SELECT after_s, action FROM session_controls WHERE session_id = ? ORDER BY seq",
           {session}))
    out.push_back({r.real(0), r.text(1)});
  return out;
}

std::int64_t SessionStore::add_note(const std::string& patient, const std::string& author,
                                    const std::string& text, std::optional<std::int64_t> session) {
  if (text.empty()) throw UsageError("a note needs text");
  Transaction tx(*db_);
  const std::int64_t pid = patient_id(patient);
  if (session) {
    const auto owner = db_->query("SELECT patient_id FROM sessions WHERE id = ?", {*session});
    if (owner.empty() || owner[0].integer(0) != pid)
      throw InputError("no session " + std::to_string(*session) + " of patient '" + patient + "'");
  }
  const auto rows = db_->query(
      "INSERT INTO notes (patient_id, session_id, author, created_at, text) VALUES (?, ?, ?, ?, ?) "
      "RETURNING id",
      {pid, session ? Value{*session} : Value{}, author, utc_timestamp(), text});
  tx.commit();
  return rows.at(0).integer(0);
}

std::vector<Note> SessionStore::notes(const std::string& patient) {
  const std::int64_t pid = patient_id(patient);
  std::vector<Note> out;
  for (const Row& r : db_->query("SELECT id, session_id, author, created_at, text FROM notes "
                                 "WHERE patient_id = ? ORDER BY created_at, id",
                                 {pid})) {
    Note n;
    n.id = r.integer(0);
    n.patient = patient;
    if (!r.is_null(1)) n.session = r.integer(1);
    n.author = r.text(2);
    n.created_at = r.text(3);
    n.text = r.text(4);
    out.push_back(std::move(n));
  }
  return out;
}

std::vector<ProgressRow> SessionStore::progress(const std::string& patient) {
  const std::int64_t pid = patient_id(patient);
  std::vector<ProgressRow> out;
  for (const Row& r : db_->query(kProgressSql, {pid})) {
    ProgressRow p;
    p.session = r.integer(0);
    p.started_at = r.text(1);
    p.exercise = r.text(2);
    p.trials = static_cast<int>(r.integer(3));
    p.successes = static_cast<int>(r.integer(4));
    p.min_level = static_cast<int>(r.integer(5));
    p.max_level = static_cast<int>(r.integer(6));
    for (std::size_t i = 0; i < kMetrics.size(); ++i) p.metric_means.push_back(r.real(7 + i));
    out.push_back(std::move(p));
  }
  return out;
}

std::filesystem::path default_database_path() {
  if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "armtrack" / "armtrack.db";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".local" / "share" / "armtrack" / "armtrack.db";
  return "armtrack.db";
}

namespace {
std::string hex(const unsigned char* md, unsigned int len) {
  std::string out;
  char b[3];
  for (unsigned int i = 0; i < len; ++i) {
    std::snprintf(b, sizeof b, "%02x", md[i]);
    out += b;
  }
  return out;
}
}  // namespace

std::string sha256_hex(std::string_view data) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md;
  unsigned int len = 0;
  EVP_Digest(data.data(), data.size(), md.data(), &len, EVP_sha256(), nullptr);
  return hex(md.data(), len);
}

std::string file_sha256(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot read (for its SHA-256)");
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
  std::array<char, 1 << 16> buf;
  while (in) {
    in.read(buf.data(), buf.size());
    if (in.gcount() > 0) EVP_DigestUpdate(ctx, buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  std::array<unsigned char, EVP_MAX_MD_SIZE> md;
  unsigned int len = 0;
  EVP_DigestFinal_ex(ctx, md.data(), &len);
  EVP_MD_CTX_free(ctx);
  return hex(md.data(), len);
}

}  // namespace armtrack::store
