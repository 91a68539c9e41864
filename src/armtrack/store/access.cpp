// The store's access tables (docs/access.md): tokens kept as their SHA-256 only, the audit log,
// and the plans a therapist prescribes. Part of SessionStore (session_store.hpp).
#include <openssl/rand.h>

#include <array>
#include <cstdio>

#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::store {
namespace {

Value text_or_null(const std::string& s) {
  return s.empty() ? Value{} : Value{s};
}

/// 24 random bytes from OpenSSL's CSPRNG as 48 hex digits (URL-safe, 192 bits).
std::string new_token() {
  std::array<unsigned char, 24> bytes{};
  if (RAND_bytes(bytes.data(), static_cast<int>(bytes.size())) != 1)
    throw InputError("cannot make a token: the system's random generator failed");
  std::string out;
  char b[3];
  for (const unsigned char c : bytes) {
    std::snprintf(b, sizeof b, "%02x", c);
    out += b;
  }
  return out;
}

const char* const kTokenSelect =
    "SELECT t.id, t.role, t.label, p.code, t.created_at, t.revoked_at FROM access_tokens t "
    "LEFT JOIN patients p ON p.id = t.patient_id ";

AccessToken token_from_row(const Row& r) {
  return {r.integer(0), r.text(1), r.text(2), r.text(3), r.text(4), r.text(5)};
}

const char* const kPlanSelect =
    "SELECT pp.id, p.code, pp.plan_json, pp.author, pp.created_at, pp.taken_by_session "
    "FROM prescribed_plans pp JOIN patients p ON p.id = pp.patient_id ";

PrescribedPlan plan_from_row(const Row& r) {
  PrescribedPlan p{r.integer(0), r.text(1), r.text(2), r.text(3), r.text(4), std::nullopt};
  if (!r.is_null(5)) p.taken_by_session = r.integer(5);
  return p;
}

}  // namespace

std::string SessionStore::add_token(const std::string& role, const std::string& label,
                                    const std::string& patient) {
  if (role != "patient" && role != "therapist" && role != "admin")
    throw UsageError("the role must be patient, therapist or admin (got '" + role + "')");
  check_token_label(label);
  if (role == "patient" && patient.empty())
    throw UsageError("a patient token needs --patient CODE (the patient it belongs to)");
  if (role != "patient" && !patient.empty())
    throw UsageError("a " + role + " token is for every patient: drop --patient");
  Transaction tx(*db_);
  const Value pid = patient.empty() ? Value{} : Value{patient_id(patient)};
  if (!db_->query("SELECT 1 FROM access_tokens WHERE label = ?", {label}).empty())
    throw InputError("a token labelled '" + label + "' exists already (labels stay unique)");
  const std::string token = new_token();
  db_->exec(
      "INSERT INTO access_tokens (role, label, patient_id, token_sha256, created_at) "
      "VALUES (?, ?, ?, ?, ?)",
      {role, label, pid, sha256_hex(token), utc_timestamp()});
  tx.commit();
  return token;
}

std::vector<AccessToken> SessionStore::tokens() {
  std::vector<AccessToken> out;
  for (const Row& r : db_->query(std::string(kTokenSelect) + "ORDER BY t.id"))
    out.push_back(token_from_row(r));
  return out;
}

void SessionStore::revoke_token(const std::string& label) {
  Transaction tx(*db_);
  const auto rows = db_->query("SELECT revoked_at FROM access_tokens WHERE label = ?", {label});
  if (rows.empty()) throw InputError("no token labelled '" + label + "'");
  if (!rows[0].is_null(0))
    throw InputError("the token '" + label + "' was revoked already (" + rows[0].text(0) + ")");
  db_->exec("UPDATE access_tokens SET revoked_at = ? WHERE label = ?", {utc_timestamp(), label});
  tx.commit();
}

std::optional<AccessToken> SessionStore::find_token(std::string_view token) {
  if (token.empty()) return std::nullopt;
  const auto rows = db_->query(
      std::string(kTokenSelect) + "WHERE t.token_sha256 = ? AND t.revoked_at IS NULL",
      {sha256_hex(token)});
  if (rows.empty()) return std::nullopt;
  return token_from_row(rows[0]);
}

void SessionStore::audit(const AuditEntry& e) {
  db_->exec(
      "INSERT INTO audit_log (at, actor_label, actor_role, action, patient_code, detail) "
      "VALUES (?, ?, ?, ?, ?, ?)",
      {e.at.empty() ? utc_timestamp() : e.at, e.actor_label, e.actor_role, e.action,
       text_or_null(e.patient), text_or_null(e.detail)});
}

std::vector<AuditEntry> SessionStore::audit_log(const std::optional<std::string>& patient,
                                                std::size_t limit) {
  std::string sql =
      "SELECT id, at, actor_label, actor_role, action, patient_code, detail FROM audit_log ";
  std::vector<Value> params;
  if (patient) {
    sql += "WHERE patient_code = ? ";
    params.emplace_back(*patient);
  }
  sql += "ORDER BY id DESC LIMIT ?";
  params.emplace_back(static_cast<std::int64_t>(limit));
  std::vector<AuditEntry> out;
  for (const Row& r : db_->query(sql, params))
    out.push_back({r.integer(0), r.text(1), r.text(2), r.text(3), r.text(4), r.text(5), r.text(6)});
  return out;
}

std::int64_t SessionStore::prescribe_plan(const std::string& patient, const std::string& plan_json,
                                          const std::string& author) {
  if (plan_json.empty()) throw UsageError("a prescribed plan needs its JSON");
  Transaction tx(*db_);
  const std::int64_t pid = patient_id(patient);
  const auto rows = db_->query(
      "INSERT INTO prescribed_plans (patient_id, plan_json, author, created_at) "
      "VALUES (?, ?, ?, ?) RETURNING id",
      {pid, plan_json, author, utc_timestamp()});
  tx.commit();
  return rows.at(0).integer(0);
}

std::vector<PrescribedPlan> SessionStore::prescribed_plans(const std::string& patient) {
  const std::int64_t pid = patient_id(patient);
  std::vector<PrescribedPlan> out;
  for (const Row& r :
       db_->query(std::string(kPlanSelect) + "WHERE pp.patient_id = ? ORDER BY pp.id DESC", {pid}))
    out.push_back(plan_from_row(r));
  return out;
}

std::optional<PrescribedPlan> SessionStore::pending_plan(const std::string& patient) {
  const std::int64_t pid = patient_id(patient);
  const auto rows = db_->query(std::string(kPlanSelect) +
                                   "WHERE pp.patient_id = ? AND pp.taken_by_session IS NULL "
                                   "ORDER BY pp.id DESC LIMIT 1",
                               {pid});
  if (rows.empty()) return std::nullopt;
  return plan_from_row(rows[0]);
}

void SessionStore::take_plan(std::int64_t plan, std::int64_t session) {
  Transaction tx(*db_);
  const auto rows =
      db_->query("SELECT taken_by_session FROM prescribed_plans WHERE id = ?", {plan});
  if (rows.empty()) throw InputError("no prescribed plan " + std::to_string(plan));
  if (!rows[0].is_null(0))
    throw InputError("prescribed plan " + std::to_string(plan) + " was taken by session " +
                     rows[0].text(0) + " already");
  db_->exec("UPDATE prescribed_plans SET taken_by_session = ? WHERE id = ?", {session, plan});
  tx.commit();
}

}  // namespace armtrack::store
