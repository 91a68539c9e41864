// Clinic sync end to end (docs/clinic.md): a home store uploads finished sessions to a clinic
// server over TLS through a link that drops every ~0.5 s — on a SQLite and on a PostgreSQL clinic
// store. Also: the offer's JSON round trip, idempotence, the SHA-256 check, the token's patient,
// an untrusted certificate, the server's body rules.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "armtrack/core/error.hpp"
#include "armtrack/store/sync_store.hpp"
#include "armtrack/sync/https_client.hpp"
#include "armtrack/sync/offer.hpp"
#include "armtrack/sync/uploader.hpp"
#include "store/store_backends.hpp"
#include "sync/drop_proxy.hpp"
#include "sync/sync_fixture.hpp"

namespace armtrack {
namespace {

using namespace std::chrono_literals;
using testing::TempDir;

constexpr const char* kToken = "home-token-of-P-1-0123456789";
constexpr const char* kOtherToken = "home-token-of-P-2-0123456789";

template <typename Backend>
class SyncTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!Backend::available(why)) GTEST_SKIP() << "PostgreSQL clinic skipped: " << why;
    backend_ = std::make_unique<Backend>();
    testing::make_certificate(dir_.path());
    home_ = std::make_unique<store::SessionStore>((dir_ / "home.db").string());
    clinic_ = std::make_unique<testing::Clinic>(
        backend_->location(), dir_.path(),
        std::vector<std::pair<std::string, std::string>>{{kToken, "P-1"}, {kOtherToken, "P-2"}});
  }
  sync::UploadOptions options(std::uint16_t port) const {
    sync::UploadOptions o;
    o.remote = "https://127.0.0.1:" + std::to_string(port);
    o.token = kToken;
    o.ca_file = dir_ / "cert.pem";
    o.chunk_bytes = 64 * 1024;
    o.backoff_first = 20ms;
    o.backoff_max = 200ms;
    o.timeout = 5000ms;
    o.give_up_after = 30000ms;
    return o;
  }
  std::int64_t session_with_log(const std::string& name, double seconds, int live = 1,
                                const std::string& patient = "P-1") {
    testing::write_raw_log(dir_ / name, seconds);
    return testing::add_finished_session(*home_, patient, dir_ / name, 5, live);
  }

  TempDir dir_;
  std::unique_ptr<Backend> backend_;
  std::unique_ptr<store::SessionStore> home_;
  std::unique_ptr<testing::Clinic> clinic_;
};

using Backends = ::testing::Types<testing::SqliteBackend, testing::PostgresBackend>;
TYPED_TEST_SUITE(SyncTest, Backends, testing::BackendNames);

// The target of issue 14 at test scale: drops every ~0.5 s at 1 MB/s, the upload completes,
// the clinic's copy has the SHA-256, the session and its trials arrive once.
TYPED_TEST(SyncTest, UploadsThroughALinkThatDropsAndStoresNothingTwice) {
  const std::int64_t id = this->session_with_log("a.atlog", 200);  // ~2.3 MB
  const auto home_session = this->home_->session(id);
  testing::DropProxy proxy(this->clinic_->port(), 500ms, 1.0e6);
  sync::UploadOptions o = this->options(proxy.port());
  std::int64_t last_progress = 0;
  o.progress = [&](const sync::UploadProgress& p) {
    EXPECT_GE(p.bytes_acked, last_progress);
    last_progress = p.bytes_acked;
  };
  const sync::SyncReport r = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(r.stored, 1) << r.error;
  EXPECT_EQ(r.left, 0);
  EXPECT_EQ(r.failed, 0);
  EXPECT_GT(proxy.cuts(), 0) << "the link never dropped: the test did not test resuming";
  EXPECT_GT(r.retries, 0);
  EXPECT_GE(r.bytes_sent, r.bytes_acked);
  const auto size = static_cast<std::int64_t>(std::filesystem::file_size(home_session.raw_log));
  EXPECT_EQ(r.bytes_acked, size);
  EXPECT_EQ(last_progress, size);

  auto& clinic = this->clinic_->store();
  const auto there = clinic.sessions("P-1");
  ASSERT_EQ(there.size(), 1u);
  EXPECT_EQ(there[0].raw_log_sha256, home_session.raw_log_sha256);
  EXPECT_EQ(store::file_sha256(there[0].raw_log), home_session.raw_log_sha256);
  EXPECT_EQ(there[0].raw_log.filename().string(), home_session.raw_log_sha256 + ".atlog");
  EXPECT_EQ(there[0].status, "complete");
  EXPECT_EQ(there[0].started_at, home_session.started_at);
  EXPECT_EQ(there[0].ended_at, home_session.ended_at);
  EXPECT_EQ(there[0].plan_json, home_session.plan_json);
  EXPECT_EQ(there[0].calibration, "board.cal");  // the file's name, not the home's path
  EXPECT_EQ(there[0].log_to_s, 3600.0);
  const auto home_trials = this->home_->trials(id);
  const auto clinic_trials = clinic.trials(there[0].id);
  ASSERT_EQ(clinic_trials.size(), home_trials.size());
  for (std::size_t i = 0; i < home_trials.size(); ++i)
    EXPECT_EQ(clinic_trials[i].to_csv_row(), home_trials[i].to_csv_row());
  EXPECT_EQ(clinic.controls(there[0].id).size(), 2u);
  const auto patient = clinic.find_patient("P-1");
  ASSERT_TRUE(patient);
  EXPECT_EQ(patient->side, "left");
  EXPECT_EQ(patient->device, "");  // the home's device path does not leave it
  // No partial upload left behind.
  EXPECT_FALSE(std::filesystem::exists(this->clinic_->sync().partial_path("P-1", home_session.raw_log_sha256)));

  store::SyncStore q(*this->home_);
  const auto st = q.state(id, "https://127.0.0.1:" + std::to_string(proxy.port()));
  EXPECT_EQ(st.status, "done");
  EXPECT_EQ(st.remote_session, there[0].id);

  // A second run: nothing queued, nothing sent, nothing stored.
  const sync::SyncReport again = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(again.stored + again.already, 0);
  EXPECT_EQ(again.bytes_sent, 0);
  EXPECT_EQ(clinic.sessions("P-1").size(), 1u);

  // A home system that lost its queue offers it again: "already have it", 0 bytes, 1 session.
  this->home_->database().exec("DELETE FROM sync_state");
  const sync::SyncReport lost = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(lost.already, 1);
  EXPECT_EQ(lost.bytes_sent, 0);
  EXPECT_EQ(clinic.sessions("P-1").size(), 1u);
}

// Two engine sessions of one live run share its raw log: the log goes up once, both sessions
// are stored.
TYPED_TEST(SyncTest, SessionsSharingALogUploadItOnce) {
  testing::write_raw_log(this->dir_ / "run.atlog", 20);
  testing::add_finished_session(*this->home_, "P-1", this->dir_ / "run.atlog", 2, 1);
  testing::add_finished_session(*this->home_, "P-1", this->dir_ / "run.atlog", 3, 2);
  const sync::SyncReport r = sync::sync_sessions(*this->home_, this->options(this->clinic_->port()));
  EXPECT_EQ(r.stored, 2) << r.error;
  EXPECT_EQ(r.bytes_sent, static_cast<std::int64_t>(std::filesystem::file_size(this->dir_ / "run.atlog")));
  EXPECT_EQ(this->clinic_->store().sessions("P-1").size(), 2u);
}

// A patient's token reaches only that patient: P-2's sessions with P-1's token get 403 and
// the run stops with one line; nothing is stored.
TYPED_TEST(SyncTest, APatientTokenUploadsOnlyItsOwnPatient) {
  this->session_with_log("b.atlog", 5, 1, "P-2");
  try {
    sync::sync_sessions(*this->home_, this->options(this->clinic_->port()));
    FAIL() << "expected a refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("HTTP 403"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(this->clinic_->store().sessions().empty());
  auto o = this->options(this->clinic_->port());
  o.token = "not-a-token-of-anyone-at-all";
  EXPECT_THROW(sync::sync_sessions(*this->home_, o), InputError);
  o.token = kOtherToken;
  EXPECT_EQ(sync::sync_sessions(*this->home_, o).stored, 1);
}

// The bytes must be the log the SHA-256 names: a wrong upload is discarded whole with a clear
// error and nothing is stored; the right one afterwards goes through.
TYPED_TEST(SyncTest, ALogWhoseSha256DoesNotMatchIsDiscarded) {
  const std::int64_t id = this->session_with_log("c.atlog", 5);
  const sync::Offer offer = sync::make_offer(*this->home_, this->home_->session(id));
  sync::HttpsClient c({sync::parse_remote_url("https://127.0.0.1:" + std::to_string(this->clinic_->port())),
                       this->dir_ / "cert.pem", 5000ms, {}});
  const std::string base = "/api/sync/patients/P-1";
  auto r = c.request("POST", base + "/sessions", kToken, sync::offer_to_json(offer), "application/json");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(nlohmann::json::parse(r.body)["state"], "upload");
  std::string wrong(static_cast<std::size_t>(offer.log_bytes), 'x');
  const std::string put = base + "/logs/" + offer.sha256 + "?offset=0&size=" + std::to_string(offer.log_bytes);
  r = c.request("PUT", put, kToken, wrong.substr(0, 1000), "application/octet-stream");
  ASSERT_EQ(r.status, 200) << r.body;
  r = c.request("PUT", put, kToken, wrong.substr(1000), "application/octet-stream");
  EXPECT_EQ(r.status, 409) << "a chunk at the wrong offset";
  r = c.request("PUT", base + "/logs/" + offer.sha256 + "?offset=1000&size=" + std::to_string(offer.log_bytes),
                kToken, wrong.substr(1000), "application/octet-stream");
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(r.body.find("SHA-256 mismatch"), std::string::npos) << r.body;
  r = c.request("GET", base + "/logs/" + offer.sha256, kToken);
  EXPECT_EQ(nlohmann::json::parse(r.body)["bytes"], 0) << "the partial upload was discarded";
  r = c.request("POST", base + "/sessions", kToken, sync::offer_to_json(offer), "application/json");
  EXPECT_EQ(nlohmann::json::parse(r.body)["state"], "upload") << "nothing stored";
  EXPECT_TRUE(this->clinic_->store().sessions().empty());
  // Not octet-stream, or a malformed offer: refused.
  r = c.request("PUT", put, kToken, "{}", "application/json");
  EXPECT_EQ(r.status, 415);
  r = c.request("POST", base + "/sessions", kToken, "{\"patient\":1}", "application/json");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(sync::sync_sessions(*this->home_, this->options(this->clinic_->port())).stored, 1);
}

// The home side refuses a certificate it cannot verify, with one line, and does not retry.
TYPED_TEST(SyncTest, AnUntrustedCertificateIsRefused) {
  this->session_with_log("d.atlog", 2);
  auto o = this->options(this->clinic_->port());
  o.ca_file.clear();  // the system's CAs do not know the self-signed clinic
  try {
    sync::sync_sessions(*this->home_, o);
    FAIL() << "expected a certificate error";
  } catch (const sync::CertificateError& e) {
    EXPECT_NE(std::string(e.what()).find("not trusted"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--ca"), std::string::npos) << e.what();
  }
  // The certificate is for 127.0.0.1 and localhost, not for another name of this host.
  TempDir other;
  testing::make_certificate(other.path(), "other");
  o.ca_file = other / "cert.pem";
  EXPECT_THROW(sync::sync_sessions(*this->home_, o), sync::CertificateError);
  EXPECT_TRUE(this->clinic_->store().sessions().empty());
}

// Offline: the server is unreachable; the run gives up after give_up_after with the session
// still queued, and a later run uploads it.
TYPED_TEST(SyncTest, OfflineKeepsTheQueue) {
  this->session_with_log("e.atlog", 2);
  auto o = this->options(1);  // nothing listens on port 1
  o.give_up_after = 300ms;
  const sync::SyncReport r = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(r.left, 1);
  EXPECT_GT(r.retries, 1);
  EXPECT_NE(r.error.find("cannot connect"), std::string::npos) << r.error;
  store::SyncStore q(*this->home_);
  EXPECT_EQ(q.states("https://127.0.0.1:1").at(0).status, "pending");
  EXPECT_GT(q.states("https://127.0.0.1:1").at(0).attempts, 1);
  EXPECT_EQ(sync::sync_sessions(*this->home_, this->options(this->clinic_->port())).stored, 1);
}

// The other way (docs/clinic.md, 'Plans from the clinic'): a plan a therapist prescribes at the
// clinic arrives in the home store after a sync, once, as the plan the next session takes; it
// supersedes an older undelivered one; a plan fetched again (its acknowledgement lost) is not
// stored twice; a patient's token reads only that patient's plan.
TYPED_TEST(SyncTest, APlanPrescribedAtTheClinicArrivesAtHomeOnce) {
  using nlohmann::json;
  this->session_with_log("p.atlog", 2);
  const auto o = this->options(this->clinic_->port());
  auto r = sync::sync_sessions(*this->home_, o);  // the upload makes P-1 known at the clinic
  EXPECT_EQ(r.stored, 1) << r.error;
  EXPECT_EQ(r.plans, 0);
  auto& clinic = this->clinic_->store();
  const std::string older = R"({"exercises":[{"exercise":"reach","level":1,"repetitions":2}]})";
  const std::string plan = R"({"exercises":[{"exercise":"reach","level":2,"repetitions":4}]})";
  clinic.prescribe_plan("P-1", older, "therapist-anna");
  const std::int64_t clinic_id = clinic.prescribe_plan("P-1", plan, "therapist-anna");

  r = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(r.plans, 1) << r.error;
  EXPECT_FALSE(r.plans_failed) << r.error;
  auto home_plans = this->home_->prescribed_plans("P-1");
  ASSERT_EQ(home_plans.size(), 1u);
  EXPECT_EQ(json::parse(home_plans[0].plan_json), json::parse(plan));
  EXPECT_EQ(home_plans[0].author, "therapist-anna");
  EXPECT_EQ(home_plans[0].created_at, clinic.prescribed_plans("P-1")[0].created_at);
  const auto pending = this->home_->pending_plan("P-1");
  ASSERT_TRUE(pending);
  EXPECT_EQ(pending->id, home_plans[0].id);
  const auto origin = this->home_->database().query(
      "SELECT clinic_remote, clinic_plan_id FROM prescribed_plans WHERE id = ?", {pending->id});
  EXPECT_EQ(origin.at(0).text(0), sync::parse_remote_url(o.remote).text());
  EXPECT_EQ(origin.at(0).integer(1), clinic_id);
  store::SyncStore clinic_q(clinic);
  EXPECT_FALSE(clinic_q.undelivered_plan("P-1")) << "delivered, and the older one superseded";

  // Nothing new: nothing fetched. The acknowledgement lost: fetched again, stored once.
  r = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(r.plans, 0);
  clinic.database().exec("UPDATE prescribed_plans SET delivered_at = NULL");
  r = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(r.plans, 0) << r.error;
  EXPECT_FALSE(r.plans_failed) << r.error;
  EXPECT_EQ(this->home_->prescribed_plans("P-1").size(), 1u);
  EXPECT_FALSE(clinic_q.undelivered_plan("P-1"));

  // A plan of P-2: P-1's token gets 403 for it, and its sync skips P-2 (known at home too).
  store::Patient p2;
  p2.code = "P-2";
  clinic.add_patient(p2);
  this->home_->add_patient(p2);
  clinic.prescribe_plan("P-2", plan, "therapist-anna");
  sync::HttpsClient c({sync::parse_remote_url(o.remote), this->dir_ / "cert.pem", 5000ms, {}});
  auto got = c.request("GET", "/api/sync/patients/P-2/plan", kToken);
  EXPECT_EQ(got.status, 403) << got.body;
  EXPECT_EQ(got.body.find("repetitions"), std::string::npos) << got.body;
  got = c.request("POST", "/api/sync/patients/P-2/plan/delivered", kToken, R"({"plan":1})",
                  "application/json");
  EXPECT_EQ(got.status, 403) << got.body;
  r = sync::sync_sessions(*this->home_, o);
  EXPECT_EQ(r.plans, 0);
  EXPECT_FALSE(r.plans_failed) << r.error;
  EXPECT_TRUE(this->home_->prescribed_plans("P-2").empty());
  EXPECT_TRUE(clinic_q.undelivered_plan("P-2")) << "still waiting for P-2's own home system";
  // P-2's token: GET answers the plan; a bad acknowledgement is refused.
  got = c.request("GET", "/api/sync/patients/P-2/plan", kOtherToken);
  ASSERT_EQ(got.status, 200) << got.body;
  EXPECT_EQ(json::parse(got.body)["state"], "plan");
  EXPECT_EQ(json::parse(got.body)["plan"], json::parse(plan));
  got = c.request("POST", "/api/sync/patients/P-2/plan/delivered", kOtherToken,
                  R"({"plan":"x"})", "application/json");
  EXPECT_EQ(got.status, 400) << got.body;
  got = c.request("POST", "/api/sync/patients/P-2/plan/delivered", kOtherToken,
                  json{{"plan", clinic_id}}.dump(), "application/json");
  EXPECT_EQ(got.status, 404) << "P-1's plan id is not P-2's: " << got.body;
}

// The queue's table on either backend (a home store may be PostgreSQL too): the upsert of each
// state change, unsent() and its failed sessions.
TYPED_TEST(SyncTest, QueueStateOnThisBackend) {
  store::SessionStore db(this->backend_->location());
  testing::write_raw_log(this->dir_ / "q.atlog", 1);
  const auto a = testing::add_finished_session(db, "P-1", this->dir_ / "q.atlog", 1, 1);
  const auto b = testing::add_finished_session(db, "P-1", this->dir_ / "q.atlog", 1, 2);
  store::NewSession running;
  running.patient = "P-1";
  running.source = "demo";
  running.raw_log = this->dir_ / "q.atlog";
  db.begin_session(running);  // not finished: never queued
  store::SyncStore q(db);
  const std::string remote = "https://clinic:8443";
  ASSERT_EQ(q.unsent(remote, false).size(), 2u);
  EXPECT_EQ(q.state(a, remote).status, "pending");
  q.record_error(a, remote, "cannot connect", false);
  q.record_progress(a, remote, 1000);
  q.record_error(a, remote, "reset", false);
  auto st = q.state(a, remote);
  EXPECT_EQ(st.status, "uploading");
  EXPECT_EQ(st.bytes_acked, 1000);
  EXPECT_EQ(st.attempts, 2);
  EXPECT_EQ(st.last_error, "reset");
  q.record_done(a, remote, 77, 5000);
  st = q.state(a, remote);
  EXPECT_EQ(st.status, "done");
  EXPECT_EQ(st.remote_session, 77);
  EXPECT_EQ(st.bytes_acked, 5000);
  EXPECT_FALSE(st.acked_at.empty());
  q.record_error(b, remote, "refused", true);
  EXPECT_TRUE(q.unsent(remote, false).empty());
  ASSERT_EQ(q.unsent(remote, true).size(), 1u);
  EXPECT_EQ(q.unsent(remote, true)[0].id, b);
  EXPECT_EQ(q.unsent("https://other:1", false).size(), 2u) << "per clinic server";
  EXPECT_EQ(q.states(remote).size(), 2u);
}

TEST(SyncOffer, JsonRoundTripKeepsEveryField) {
  TempDir dir;
  store::SessionStore home((dir / "h.db").string());
  testing::write_raw_log(dir / "x.atlog", 1);
  const auto id = testing::add_finished_session(home, "P-9", dir / "x.atlog", 4);
  const sync::Offer a = sync::make_offer(home, home.session(id));
  const sync::Offer b = sync::offer_from_json(sync::offer_to_json(a));
  EXPECT_EQ(sync::offer_to_json(b), sync::offer_to_json(a));
  EXPECT_EQ(sync::origin_key(b), sync::origin_key(a));
  EXPECT_EQ(b.trials.size(), 4u);
  EXPECT_EQ(b.trials[2].to_csv_row(), a.trials[2].to_csv_row());
  EXPECT_EQ(sync::offer_to_json(a).find(dir.path().string()), std::string::npos)
      << "no local path in the offer";
  EXPECT_EQ(sync::offer_to_json(a).find("rfcomm"), std::string::npos);
  EXPECT_THROW(sync::offer_from_json("[]"), InputError);
  EXPECT_THROW(sync::offer_from_json("{\"patient\":{},\"session\":{},\"raw_log\":{}}"), std::exception);
  // A log that changed since the session ended is not offered.
  std::ofstream(dir / "x.atlog", std::ios::app) << "more";
  EXPECT_THROW(sync::make_offer(home, home.session(id)), InputError);
}

TEST(SyncOffer, RemoteUrls) {
  EXPECT_EQ(sync::parse_remote_url("https://clinic.example:8443/").text(), "https://clinic.example:8443");
  EXPECT_EQ(sync::parse_remote_url("https://clinic.example").port, 443);
  EXPECT_EQ(sync::parse_remote_url("https://[::1]:9").host, "::1");
  EXPECT_THROW(sync::parse_remote_url("http://clinic"), UsageError);
  EXPECT_THROW(sync::parse_remote_url("https://clinic:99999"), UsageError);
  EXPECT_THROW(sync::parse_remote_url("https://clinic/path"), UsageError);
}

}  // namespace
}  // namespace armtrack
