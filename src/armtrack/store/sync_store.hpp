// The store's side of clinic sync (docs/clinic.md): on a home system, how far each finished
// session's upload to a clinic server got (table sync_state); on a clinic server, the sessions
// that arrived from home systems (table received_sessions: a second upload of one is found and
// nothing is stored twice). Byte counts are of the raw log; times UTC ISO 8601.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "armtrack/store/session_store.hpp"

namespace armtrack::store {

/// One session's upload to one clinic server (`remote`: its https://host:port).
struct SyncState {
  std::int64_t session = 0;
  std::string remote;
  std::string status = "pending";  ///< pending, uploading, done, failed
  std::int64_t bytes_acked = 0;    ///< raw-log bytes the server confirmed it holds
  int attempts = 0;                ///< failed attempts so far
  std::string last_error;          ///< one line; empty when none
  std::string updated_at;
  std::string acked_at;                     ///< when the server stored the session
  std::optional<std::int64_t> remote_session;  ///< its id on the server
};

/// A session a clinic server received.
struct ReceivedSession {
  std::int64_t session = 0;  ///< its id in this store
  std::string origin_key;    ///< what identifies it at home (sync/offer.hpp's origin_key)
  std::string raw_log_sha256;
  std::int64_t raw_log_bytes = 0;
  std::string received_at;
  std::string received_from;  ///< the uploading token's label
};

class SyncStore {
 public:
  explicit SyncStore(SessionStore& store) : store_(store), db_(store.database()) {}

  // --- home side ---
  /// Finished sessions (ended, with a raw log SHA-256) whose upload to `remote` is not done,
  /// oldest first; `failed` ones (given up on) only when `include_failed`.
  std::vector<SessionRecord> unsent(const std::string& remote, bool include_failed);
  /// The state of one upload (status "pending", nothing acknowledged, when it has none).
  SyncState state(std::int64_t session, const std::string& remote);
  /// Every upload to `remote` that has a state, by session.
  std::vector<SyncState> states(const std::string& remote);
  /// The server holds `bytes_acked` bytes of the session's log (status uploading).
  void record_progress(std::int64_t session, const std::string& remote, std::int64_t bytes_acked);
  /// An attempt failed (attempts + 1); `give_up`: status failed, not retried by default.
  void record_error(std::int64_t session, const std::string& remote, const std::string& error,
                    bool give_up);
  /// The server stored the session as `remote_session`.
  void record_done(std::int64_t session, const std::string& remote, std::int64_t remote_session,
                   std::int64_t bytes);

  /// Stores `plan` — plan `plan.id` of clinic server `remote`, for `plan.patient` — as a
  /// prescribed plan here (same JSON, author and time; clinic_remote and clinic_plan_id say
  /// where it came from), unless it is stored already. Returns its id here and whether it is new.
  /// InputError if the patient is unknown here.
  std::pair<std::int64_t, bool> receive_plan(const PrescribedPlan& plan, const std::string& remote);

  // --- clinic side ---
  /// The patient's newest plan prescribed on this server (not received from another) that is not
  /// delivered to the home system yet; none when there is none or the patient is unknown here.
  std::optional<PrescribedPlan> undelivered_plan(const std::string& patient);
  /// The home system stored `plan`: it and the patient's older plans (superseded by it) are
  /// delivered. InputError if the patient has no such plan here.
  void mark_plan_delivered(const std::string& patient, std::int64_t plan);

  std::optional<ReceivedSession> find_received(const std::string& patient,
                                               const std::string& origin_key);
  /// Stores an uploaded session whole — its record (status, times, SHA-256 as sent; `raw_log` is
  /// the file on this server), trials and controls — and its receipt, in one transaction.
  /// Returns its id here. InputError if the patient is unknown or it was received already.
  std::int64_t import_session(const SessionRecord& session,
                              const std::vector<train::TrialResult>& trials,
                              const std::vector<SessionControl>& controls,
                              const std::string& origin_key, std::int64_t raw_log_bytes,
                              const std::string& received_from);

 private:
  void upsert(std::int64_t session, const std::string& remote, const std::string& sql_set,
              const std::vector<Value>& values);

  SessionStore& store_;
  Database& db_;
};

}  // namespace armtrack::store
