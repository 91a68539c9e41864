#include "armtrack/store/schema.hpp"

#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"

namespace armtrack::store {
namespace {

/// Version 1: patients, sessions (with the patient's controls during a live session), trials
/// (every TrialResult field; NULL where the metric is NaN), each session's per-exercise summary
/// (kept with its trials, in the same transaction: what the progress query reads) and therapist
/// notes.
/// The 14 metric columns as version 1 has them (frozen: a later metric is a later migration).
const char* const kMetricsV1 = R"sql(  movement_time_s DOUBLE PRECISION,
  reach_s DOUBLE PRECISION,
  grasp_s DOUBLE PRECISION,
  transport_s DOUBLE PRECISION,
  release_s DOUBLE PRECISION,
  path_length_ratio DOUBLE PRECISION,
  peak_speed_mps DOUBLE PRECISION,
  sparc DOUBLE PRECISION,
  endpoint_error_m DOUBLE PRECISION,
  aperture_error_mm DOUBLE PRECISION,
  aperture_overshoot_mm DOUBLE PRECISION,
  drops DOUBLE PRECISION,
  rom_deg DOUBLE PRECISION,
  blocks_moved DOUBLE PRECISION,
)sql";

const std::string kVersion1 = R"sql(
CREATE TABLE patients (
  id {id},
  code TEXT NOT NULL UNIQUE,
  side TEXT NOT NULL CHECK (side IN ('left', 'right')),
  upper_arm_length_m DOUBLE PRECISION,
  forearm_length_m DOUBLE PRECISION,
  device TEXT,
  calibration_file TEXT,
  arm_config_file TEXT,
  created_at TEXT NOT NULL
);
CREATE TABLE sessions (
  id {id},
  patient_id BIGINT NOT NULL REFERENCES patients(id),
  source TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('running', 'complete', 'stopped', 'restarted')),
  started_at TEXT NOT NULL,
  ended_at TEXT,
  plan_json TEXT NOT NULL,
  seed BIGINT NOT NULL,
  workspace_mode TEXT NOT NULL,
  arm_config_json TEXT NOT NULL,
  raw_log TEXT NOT NULL,
  raw_log_format TEXT NOT NULL CHECK (raw_log_format IN ('atlog', 'imu_csv')),
  raw_log_sha256 TEXT,
  live_session INTEGER NOT NULL DEFAULT 1,
  log_from_s DOUBLE PRECISION,
  log_to_s DOUBLE PRECISION,
  calibrated_at_s DOUBLE PRECISION,
  calibration TEXT,
  notes TEXT
);
CREATE INDEX sessions_by_patient ON sessions (patient_id, started_at);
CREATE TABLE trials (
  session_id BIGINT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  trial INTEGER NOT NULL,
  exercise TEXT NOT NULL,
  level INTEGER NOT NULL,
  movement TEXT,
  start_s DOUBLE PRECISION,
  end_s DOUBLE PRECISION,
  success INTEGER NOT NULL,
  outcome TEXT NOT NULL,
)sql" + std::string(kMetricsV1) + R"sql(  PRIMARY KEY (session_id, trial)
){without_rowid};
CREATE TABLE session_exercises (
  session_id BIGINT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  exercise TEXT NOT NULL,
  trials INTEGER NOT NULL,
  successes INTEGER NOT NULL,
  min_level INTEGER NOT NULL,
  max_level INTEGER NOT NULL,
)sql" + std::string(kMetricsV1) + R"sql(  PRIMARY KEY (session_id, exercise)
){without_rowid};
CREATE TABLE session_controls (
  session_id BIGINT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  after_s DOUBLE PRECISION,
  action TEXT NOT NULL,
  PRIMARY KEY (session_id, seq)
);
CREATE TABLE notes (
  id {id},
  patient_id BIGINT NOT NULL REFERENCES patients(id),
  session_id BIGINT REFERENCES sessions(id) ON DELETE CASCADE,
  author TEXT NOT NULL,
  created_at TEXT NOT NULL,
  text TEXT NOT NULL
);
CREATE INDEX notes_by_patient ON notes (patient_id, created_at);
)sql";

/// Version 2: who may read what (docs/access.md) — access tokens (only their SHA-256), the audit
/// log of every read of a patient's data, and the plans a therapist prescribes for a patient's
/// next session. A label stays unique after its token is revoked, so the audit log's labels
/// name one token each.
const char* const kVersion2 = R"sql(
CREATE TABLE access_tokens (
  id {id},
  role TEXT NOT NULL CHECK (role IN ('patient', 'therapist', 'admin')),
  label TEXT NOT NULL UNIQUE,
  patient_id BIGINT REFERENCES patients(id),
  token_sha256 TEXT NOT NULL UNIQUE,
  created_at TEXT NOT NULL,
  revoked_at TEXT,
  CHECK ((role = 'patient') = (patient_id IS NOT NULL))
);
CREATE TABLE audit_log (
  id {id},
  at TEXT NOT NULL,
  actor_label TEXT NOT NULL,
  actor_role TEXT NOT NULL,
  action TEXT NOT NULL,
  patient_code TEXT,
  detail TEXT
);
CREATE INDEX audit_log_by_patient ON audit_log (patient_code, at);
CREATE TABLE prescribed_plans (
  id {id},
  patient_id BIGINT NOT NULL REFERENCES patients(id),
  plan_json TEXT NOT NULL,
  author TEXT NOT NULL,
  created_at TEXT NOT NULL,
  taken_by_session BIGINT REFERENCES sessions(id)
);
CREATE INDEX prescribed_plans_by_patient ON prescribed_plans (patient_id, id);
)sql";

/// Clinic sync (docs/clinic.md): on a home system, per session and clinic server, how far its
/// upload got; on a clinic server, which uploaded session each stored one is (a second upload of
/// the same session finds it here and stores nothing). Version 3.
const std::string kSyncTables = R"sql(
CREATE TABLE sync_state (
  session_id BIGINT NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  remote TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('pending', 'uploading', 'done', 'failed')),
  bytes_acked BIGINT NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0,
  last_error TEXT,
  updated_at TEXT NOT NULL,
  acked_at TEXT,
  remote_session BIGINT,
  PRIMARY KEY (session_id, remote)
);
CREATE TABLE received_sessions (
  session_id BIGINT NOT NULL PRIMARY KEY REFERENCES sessions(id) ON DELETE CASCADE,
  patient_id BIGINT NOT NULL REFERENCES patients(id),
  origin_key TEXT NOT NULL,
  raw_log_sha256 TEXT NOT NULL,
  raw_log_bytes BIGINT NOT NULL,
  received_at TEXT NOT NULL,
  received_from TEXT NOT NULL,
  UNIQUE (patient_id, origin_key)
);
)sql";

/// Plans from the clinic (docs/clinic.md, 'Plans from the clinic'). Version 4. On a clinic
/// server: when a prescribed plan was delivered to the patient's home system. On a home system:
/// which clinic plan a prescribed plan is (server and its id there), so a plan fetched twice is
/// stored once.
const char* const kVersion4 = R"sql(
ALTER TABLE prescribed_plans ADD COLUMN delivered_at TEXT;
ALTER TABLE prescribed_plans ADD COLUMN clinic_remote TEXT;
ALTER TABLE prescribed_plans ADD COLUMN clinic_plan_id BIGINT;
CREATE UNIQUE INDEX prescribed_plans_from_clinic
  ON prescribed_plans (patient_id, clinic_remote, clinic_plan_id);
)sql";

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (auto pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size()))
    s.replace(pos, from.size(), to);
}

}  // namespace

const std::vector<Migration>& schema_migrations() {
  static const std::vector<Migration> migrations{
      {1, kVersion1}, {2, kVersion2}, {3, kSyncTables}, {4, kVersion4}};
  return migrations;
}

int latest_schema_version() {
  return schema_migrations().back().version;
}

std::string migration_sql(const Migration& m, Dialect dialect) {
  std::string sql = m.sql;
  const bool lite = dialect == Dialect::kSqlite;
  // The dialects' differences, all of them: an auto-numbered key, and SQLite's compact
  // clustered tables for the two tables that are looked up by their primary key only.
  replace_all(sql, "{id}",
              lite ? "INTEGER PRIMARY KEY" : "BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY");
  replace_all(sql, "{without_rowid}", lite ? " WITHOUT ROWID" : "");
  return sql;
}

int schema_version(Database& db) {
  if (!db.has_table("schema_version")) return 0;
  const auto rows = db.query("SELECT MAX(version) FROM schema_version");
  return rows.empty() ? 0 : static_cast<int>(rows[0].integer(0));
}

int migrate(Database& db, const std::vector<Migration>& migrations) {
  const int known = migrations.empty() ? 0 : migrations.back().version;
  // Up to date: no write lock needed (readers keep reading while a session writes).
  if (const int now = schema_version(db); now == known && known > 0) return now;
  Transaction tx(db);
  // One migrating process at a time (SQLite: BEGIN IMMEDIATE holds the write lock already).
  if (db.dialect() == Dialect::kPostgres) db.exec("SELECT pg_advisory_xact_lock(1869050478)");
  if (!db.has_table("schema_version")) {
    const bool other_tables =
        db.dialect() == Dialect::kSqlite
            ? !db.query("SELECT 1 FROM sqlite_master WHERE type = 'table'").empty()
            : !db.query("SELECT 1 FROM information_schema.tables WHERE table_schema = "
                        "current_schema()")
                   .empty();
    if (other_tables)
      throw InputError(db.location() +
                       ": not an armtrack database (it has tables but no schema_version)");
    db.execute_script(
        "CREATE TABLE schema_version (version INTEGER PRIMARY KEY, applied_at TEXT NOT NULL)");
  }
  const int current = schema_version(db);
  if (current > known)
    throw InputError(db.location() + ": schema version " + std::to_string(current) +
                     " is newer than this armtrack knows (" + std::to_string(known) +
                     "); use a newer armtrack");
  for (const Migration& m : migrations) {
    if (m.version <= current) continue;
    db.execute_script(migration_sql(m, db.dialect()));
    db.exec("INSERT INTO schema_version (version, applied_at) VALUES (?, ?)",
            {std::int64_t{m.version}, utc_timestamp()});
  }
  tx.commit();
  return std::max(current, known);
}

}  // namespace armtrack::store
