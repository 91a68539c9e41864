// The session store (docs/store.md): patients by pseudonymous code, their sessions (plan, raw
// log and its SHA-256, status), each session's trials with every TrialResult field, the patient's
// controls during a live session, therapist notes, and the progress query — on SQLite or
// PostgreSQL (database.hpp), same SQL, same behaviour. Every write is its own transaction (a
// trial is committed as it ends). Errors: InputError with one line.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "armtrack/store/database.hpp"
#include "armtrack/train/trial_result.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::store {

/// Letters, digits, '-' and '_', 1..64 characters: a pseudonym, never a name the store needs.
/// Throws UsageError naming the rule otherwise.
void check_patient_code(const std::string& code);

struct Patient {
  std::string code;
  std::string side = "right";  ///< the prosthesis' side: "left" or "right"
  double upper_arm_length_m = train::kNaN;
  double forearm_length_m = train::kNaN;
  std::string device;            ///< the sensor board (serial port or its name); may be empty
  std::string calibration_file;  ///< calibration file of the board; may be empty
  std::string arm_config_file;   ///< the patient's arm.json; may be empty
  std::string created_at;        ///< UTC, ISO 8601 (set by add_patient)
};

/// How a session's raw log is kept: a live session's .atlog, or the IMU CSV `armtrack train`
/// re-scored.
enum class LogFormat : std::uint8_t { kAtlog, kImuCsv };
std::string_view log_format_name(LogFormat f);

/// What a session starts with.
struct NewSession {
  std::string patient;      ///< code; must exist
  std::string source;       ///< "serve", "demo" or "train"
  std::string plan_json;    ///< train::plan_to_json of the engine's plan
  std::uint64_t seed = 1;   ///< the engine's seed
  std::string workspace_mode = "free_space";
  std::string arm_config_json;  ///< arm.json text the tracker ran with
  std::filesystem::path raw_log;
  LogFormat log_format = LogFormat::kAtlog;
  int live_session = 1;  ///< the engine session of the live run (a new one per "start")
  double log_from_s = train::kNaN;  ///< poses after this time are the session's (NaN: all)
  std::string calibration;          ///< calibration file the session ran with; may be empty
  std::string started_at;           ///< UTC ISO 8601; empty: now
};

struct SessionRecord : NewSession {
  std::int64_t id = 0;
  std::string status;  ///< running, complete, stopped, restarted
  std::string ended_at;
  std::string raw_log_sha256;  ///< empty until the log is closed (or rebuilt)
  double log_to_s = train::kNaN;
  double calibrated_at_s = train::kNaN;
  std::string notes;
  int trials = 0;
  int successes = 0;

  /// True for a pose at `t` (s of its raw log) inside the session's window (log_from_s, log_to_s].
  bool holds_pose_at(double t) const {
    return (std::isnan(log_from_s) || t > log_from_s) && (std::isnan(log_to_s) || t <= log_to_s);
  }
  /// The workspace the session trained in (free space unless it recorded "table_top").
  train::WorkspaceMode workspace() const {
    return train::workspace_mode_from_name(workspace_mode).value_or(train::WorkspaceMode::kFreeSpace);
  }
};

/// A patient control during a live session, applied after the pose at `after_s` (NaN: before
/// the first pose): "pause", "resume" or "next". Rebuilding replays them.
struct SessionControl {
  double after_s = train::kNaN;
  std::string action;
};

struct Note {
  std::int64_t id = 0;
  std::string patient;
  std::optional<std::int64_t> session;
  std::string author;
  std::string created_at;
  std::string text;
};

/// One exercise of one session: how many trials, successes, levels and every metric's mean
/// (NaN where no trial had it).
struct ProgressRow {
  std::int64_t session = 0;
  std::string started_at;
  std::string exercise;
  int trials = 0;
  int successes = 0;
  int min_level = 0;
  int max_level = 0;
  std::vector<double> metric_means;  ///< in the order of train::metric_columns()
};

/// An access token as the store keeps it (docs/access.md): never the token itself, only its
/// SHA-256. role: patient, therapist or admin; a patient token names its patient.
struct AccessToken {
  std::int64_t id = 0;
  std::string role;
  std::string label;    ///< unique, also after revocation (the audit log names tokens by it)
  std::string patient;  ///< patient code of a patient token; empty otherwise
  std::string created_at;
  std::string revoked_at;  ///< empty while the token is valid
};

/// One line of the audit log: who (the token's label and role) did what to whose data.
struct AuditEntry {
  std::int64_t id = 0;
  std::string at;  ///< UTC ISO 8601 (set by audit())
  std::string actor_label;
  std::string actor_role;
  std::string action;   ///< e.g. "read progress", "write plan"
  std::string patient;  ///< patient code; empty for reads of no one patient (the list)
  std::string detail;
};

/// A plan a therapist prescribed for a patient's next session (train::plan_to_json text).
struct PrescribedPlan {
  std::int64_t id = 0;
  std::string patient;
  std::string plan_json;
  std::string author;
  std::string created_at;
  std::optional<std::int64_t> taken_by_session;  ///< the session that started with it
};

/// Letters, digits, '-', '_', '.' and '@', 1..64 characters. Throws UsageError otherwise.
void check_token_label(const std::string& label);

class SessionStore {
 public:
  /// Opens the database (database.hpp's open_database) and brings its schema up to date.
  explicit SessionStore(const std::string& location);
  explicit SessionStore(std::unique_ptr<Database> db);
  ~SessionStore();
  SessionStore(const SessionStore&) = delete;
  SessionStore& operator=(const SessionStore&) = delete;

  Database& database() { return *db_; }

  /// Throws UsageError for a bad code or side, InputError for a duplicate code.
  void add_patient(Patient patient);
  std::optional<Patient> find_patient(const std::string& code);
  std::vector<Patient> patients();

  /// Throws InputError if the patient is unknown. Returns the session's id.
  std::int64_t begin_session(const NewSession& session);
  /// Commits one finished trial (its own transaction).
  void add_trial(std::int64_t session, const train::TrialResult& trial);
  /// Commits many at once (offline re-scoring, the benchmark): one transaction.
  void add_trials(std::int64_t session, const std::vector<train::TrialResult>& trials);
  void add_control(std::int64_t session, const SessionControl& control);
  void set_calibrated_at(std::int64_t session, double t_s);
  /// status: complete, stopped or restarted; sha256 of the closed raw log (may be empty).
  void end_session(std::int64_t session, const std::string& status, double log_to_s,
                   const std::string& sha256);
  void set_raw_log_sha256(std::int64_t session, const std::string& sha256);
  /// Replaces the session's trials (rebuilding from the raw log) and records the log's SHA-256,
  /// in one transaction.
  void replace_trials(std::int64_t session, const std::vector<train::TrialResult>& trials,
                      const std::string& sha256);

  /// Sessions, oldest first; of one patient if `patient` is set (InputError if unknown).
  std::vector<SessionRecord> sessions(const std::optional<std::string>& patient = std::nullopt);
  /// Throws InputError "no session N" if there is none.
  SessionRecord session(std::int64_t id);
  std::vector<train::TrialResult> trials(std::int64_t session);
  std::vector<SessionControl> controls(std::int64_t session);

  /// A therapist's note on a patient (and optionally one of its sessions).
  std::int64_t add_note(const std::string& patient, const std::string& author,
                        const std::string& text, std::optional<std::int64_t> session = {});
  std::vector<Note> notes(const std::string& patient);

  /// Per session and exercise of the patient, oldest first: the progress over sessions (from the
  /// per-exercise summaries every trial write keeps up to date).
  std::vector<ProgressRow> progress(const std::string& patient);

  // Access (store/access.cpp, docs/access.md).

  /// Creates a token of `role` (patient, therapist, admin) named `label`; a patient token
  /// belongs to `patient` (required; the others take none). Returns the token itself — the one
  /// time it exists outside the caller: only its SHA-256 is stored. Throws UsageError for a bad
  /// role, label or patient combination, InputError for an unknown patient or a label in use.
  std::string add_token(const std::string& role, const std::string& label,
                        const std::string& patient = "");
  /// Every token, revoked ones too, oldest first.
  std::vector<AccessToken> tokens();
  /// Throws InputError if there is no such label or it is revoked already.
  void revoke_token(const std::string& label);
  /// The valid (not revoked) token whose SHA-256 is the token's, if any.
  std::optional<AccessToken> find_token(std::string_view token);

  /// Appends to the audit log (at = now).
  void audit(const AuditEntry& entry);
  /// The audit log, newest first: of one patient if `patient` is set; at most `limit` lines.
  std::vector<AuditEntry> audit_log(const std::optional<std::string>& patient = std::nullopt,
                                    std::size_t limit = 1000);

  /// Prescribes a plan (checked by the caller with train::parse_plan) for the patient's next
  /// session. Throws InputError if the patient is unknown. Returns its id.
  std::int64_t prescribe_plan(const std::string& patient, const std::string& plan_json,
                              const std::string& author);
  /// The patient's prescribed plans, newest first.
  std::vector<PrescribedPlan> prescribed_plans(const std::string& patient);
  /// The newest plan of the patient that no session has taken yet.
  std::optional<PrescribedPlan> pending_plan(const std::string& patient);
  /// Marks the plan taken by `session` (InputError if it is unknown or taken already).
  void take_plan(std::int64_t plan, std::int64_t session);

 private:
  std::int64_t patient_id(const std::string& code);
  void insert_trials(std::int64_t session, const std::vector<train::TrialResult>& trials);

  std::unique_ptr<Database> db_;
};

/// $XDG_DATA_HOME/armtrack/armtrack.db, else ~/.local/share/armtrack/armtrack.db.
std::filesystem::path default_database_path();

/// SHA-256 of bytes, lower-case hex.
std::string sha256_hex(std::string_view data);
/// SHA-256 of a file, lower-case hex. Throws InputError if it cannot be read.
std::string file_sha256(const std::filesystem::path& path);

}  // namespace armtrack::store
