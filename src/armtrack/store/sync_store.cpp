#include "armtrack/store/sync_store.hpp"

#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"

namespace armtrack::store {
namespace {

const char* const kStateSelect =
    "SELECT session_id, remote, status, bytes_acked, attempts, last_error, updated_at, acked_at, "
    "remote_session FROM sync_state ";

SyncState state_from_row(const Row& r) {
  SyncState s;
  s.session = r.integer(0);
  s.remote = r.text(1);
  s.status = r.text(2);
  s.bytes_acked = r.integer(3);
  s.attempts = static_cast<int>(r.integer(4));
  s.last_error = r.text(5);
  s.updated_at = r.text(6);
  s.acked_at = r.text(7);
  if (!r.is_null(8)) s.remote_session = r.integer(8);
  return s;
}

}  // namespace

std::vector<SessionRecord> SyncStore::unsent(const std::string& remote, bool include_failed) {
  std::vector<SessionRecord> out;
  for (SessionRecord& s : store_.sessions()) {
    if (s.status == "running" || s.raw_log_sha256.empty()) continue;
    const SyncState st = state(s.id, remote);
    if (st.status == "done" || (st.status == "failed" && !include_failed)) continue;
    out.push_back(std::move(s));
  }
  return out;
}

SyncState SyncStore::state(std::int64_t session, const std::string& remote) {
  const auto rows =
      db_.query(std::string(kStateSelect) + "WHERE session_id = ? AND remote = ?", {session, remote});
  if (rows.empty()) {
    SyncState s;
    s.session = session;
    s.remote = remote;
    return s;
  }
  return state_from_row(rows[0]);
}

std::vector<SyncState> SyncStore::states(const std::string& remote) {
  std::vector<SyncState> out;
  for (const Row& r :
       db_.query(std::string(kStateSelect) + "WHERE remote = ? ORDER BY session_id", {remote}))
    out.push_back(state_from_row(r));
  return out;
}

// One statement for both dialects: INSERT … ON CONFLICT … DO UPDATE (SQLite ≥ 3.24, PostgreSQL).
void SyncStore::upsert(std::int64_t session, const std::string& remote, const std::string& sql_set,
                       const std::vector<Value>& values) {
  std::vector<Value> params{session, remote, utc_timestamp()};
  params.insert(params.end(), values.begin(), values.end());
  params.insert(params.end(), values.begin(), values.end());
  db_.exec(
      "INSERT INTO sync_state (session_id, remote, updated_at, status, bytes_acked, attempts, "
      "last_error, acked_at, remote_session) VALUES (?, ?, ?, " +
          sql_set +
          ") ON CONFLICT (session_id, remote) DO UPDATE SET updated_at = excluded.updated_at, " +
          "(status, bytes_acked, attempts, last_error, acked_at, remote_session) = (" + sql_set +
          ")",
      params);
}

void SyncStore::record_progress(std::int64_t session, const std::string& remote,
                                std::int64_t bytes_acked) {
  const SyncState s = state(session, remote);
  upsert(session, remote, "?, ?, ?, ?, NULL, NULL",
         {std::string("uploading"), bytes_acked, std::int64_t{s.attempts},
          s.last_error.empty() ? Value{} : Value{s.last_error}});
}

void SyncStore::record_error(std::int64_t session, const std::string& remote,
                             const std::string& error, bool give_up) {
  const SyncState s = state(session, remote);
  upsert(session, remote, "?, ?, ?, ?, NULL, NULL",
         {std::string(give_up ? "failed" : (s.status == "pending" ? "pending" : "uploading")),
          s.bytes_acked, std::int64_t{s.attempts + 1}, error});
}

void SyncStore::record_done(std::int64_t session, const std::string& remote,
                            std::int64_t remote_session, std::int64_t bytes) {
  const SyncState s = state(session, remote);
  upsert(session, remote, "?, ?, ?, NULL, ?, ?",
         {std::string("done"), bytes, std::int64_t{s.attempts}, utc_timestamp(), remote_session});
}

std::optional<ReceivedSession> SyncStore::find_received(const std::string& patient,
                                                        const std::string& origin_key) {
  const auto rows = db_.query(
      "SELECT r.session_id, r.origin_key, r.raw_log_sha256, r.raw_log_bytes, r.received_at, "
      "r.received_from FROM received_sessions r JOIN patients p ON p.id = r.patient_id "
      "WHERE p.code = ? AND r.origin_key = ?",
      {patient, origin_key});
  if (rows.empty()) return std::nullopt;
  const Row& r = rows[0];
  return ReceivedSession{r.integer(0), r.text(1), r.text(2), r.integer(3), r.text(4), r.text(5)};
}

std::int64_t SyncStore::import_session(const SessionRecord& s,
                                       const std::vector<train::TrialResult>& trials,
                                       const std::vector<SessionControl>& controls,
                                       const std::string& origin_key, std::int64_t raw_log_bytes,
                                       const std::string& received_from) {
  Transaction tx(db_);  // the store's writes below join it: all of the session or nothing
  if (find_received(s.patient, origin_key))
    throw InputError("session " + origin_key + " of patient '" + s.patient + "' was received already");
  const std::int64_t id = store_.begin_session(s);
  if (!trials.empty()) store_.add_trials(id, trials);
  for (const SessionControl& c : controls) store_.add_control(id, c);
  db_.exec(
      "UPDATE sessions SET status = ?, ended_at = ?, log_to_s = ?, raw_log_sha256 = ?, "
      "calibrated_at_s = ?, notes = ? WHERE id = ?",
      {s.status, s.ended_at.empty() ? Value{} : Value{s.ended_at}, s.log_to_s, s.raw_log_sha256,
       s.calibrated_at_s, s.notes.empty() ? Value{} : Value{s.notes}, id});
  db_.exec(
      "INSERT INTO received_sessions (session_id, patient_id, origin_key, raw_log_sha256, "
      "raw_log_bytes, received_at, received_from) SELECT ?, id, ?, ?, ?, ?, ? FROM patients "
      "WHERE code = ?",
      {id, origin_key, s.raw_log_sha256, raw_log_bytes, utc_timestamp(), received_from, s.patient});
  tx.commit();
  return id;
}

std::pair<std::int64_t, bool> SyncStore::receive_plan(const PrescribedPlan& plan,
                                                     const std::string& remote) {
  if (plan.plan_json.empty()) throw InputError("a plan from the clinic has no plan JSON");
  Transaction tx(db_);
  const auto pid = db_.query("SELECT id FROM patients WHERE code = ?", {plan.patient});
  if (pid.empty()) throw InputError("no patient '" + plan.patient + "' in this store");
  const std::int64_t patient_id = pid[0].integer(0);
  const auto had = db_.query(
      "SELECT id FROM prescribed_plans WHERE patient_id = ? AND clinic_remote = ? AND "
      "clinic_plan_id = ?",
      {patient_id, remote, plan.id});
  if (!had.empty()) return {had[0].integer(0), false};
  const auto rows = db_.query(
      "INSERT INTO prescribed_plans (patient_id, plan_json, author, created_at, clinic_remote, "
      "clinic_plan_id) VALUES (?, ?, ?, ?, ?, ?) RETURNING id",
      {patient_id, plan.plan_json, plan.author,
       plan.created_at.empty() ? utc_timestamp() : plan.created_at, remote, plan.id});
  tx.commit();
  return {rows.at(0).integer(0), true};
}

std::optional<PrescribedPlan> SyncStore::undelivered_plan(const std::string& patient) {
  const auto rows = db_.query(
      "SELECT pp.id, p.code, pp.plan_json, pp.author, pp.created_at, pp.taken_by_session "
      "FROM prescribed_plans pp JOIN patients p ON p.id = pp.patient_id WHERE p.code = ? AND "
      "pp.delivered_at IS NULL AND pp.clinic_plan_id IS NULL ORDER BY pp.id DESC LIMIT 1",
      {patient});
  if (rows.empty()) return std::nullopt;
  const Row& r = rows[0];
  PrescribedPlan p{r.integer(0), r.text(1), r.text(2), r.text(3), r.text(4), std::nullopt};
  if (!r.is_null(5)) p.taken_by_session = r.integer(5);
  return p;
}

void SyncStore::mark_plan_delivered(const std::string& patient, std::int64_t plan) {
  Transaction tx(db_);
  const auto rows = db_.query(
      "SELECT pp.patient_id FROM prescribed_plans pp JOIN patients p ON p.id = pp.patient_id "
      "WHERE p.code = ? AND pp.id = ?",
      {patient, plan});
  if (rows.empty())
    throw InputError("patient '" + patient + "' has no prescribed plan " + std::to_string(plan));
  db_.exec(
      "UPDATE prescribed_plans SET delivered_at = ? WHERE patient_id = ? AND id <= ? AND "
      "delivered_at IS NULL AND clinic_plan_id IS NULL",
      {utc_timestamp(), rows[0].integer(0), plan});
  tx.commit();
}

}  // namespace armtrack::store
