// The dashboard's API (live/clinic_api.hpp) over a real SQLite store, and the store's token
// check (live/store_authenticator.hpp): clinicians only, the patients, progress, sessions and
// trials, notes, the prescribed plan validated by train's parser, the live panel and the
// instruction through their callbacks, and an audit-log line for every read of a patient's data.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "armtrack/live/clinic_api.hpp"
#include "armtrack/live/store_authenticator.hpp"
#include "armtrack/train/plan.hpp"
#include "testing.hpp"

namespace armtrack::live {
namespace {

using nlohmann::json;

class ClinicApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_shared<store::SharedStore>((dir_ / "clinic.db").string());
    store_->with([&](store::SessionStore& db) {
      for (const char* code : {"P1", "P2"}) {
        store::Patient p;
        p.code = code;
        db.add_patient(p);
      }
      for (int i = 0; i < 2; ++i) {
        store::NewSession s;
        s.patient = "P1";
        s.source = "demo";
        s.plan_json = R"({"rest_s":2,"exercises":[]})";
        s.arm_config_json = "{}";
        s.raw_log = "/tmp/x.atlog";
        s.started_at = "2026-01-0" + std::to_string(i + 1) + "T10:00:00Z";
        session_[i] = db.begin_session(s);
        train::TrialResult t;
        t.trial = 1;
        t.exercise = train::ExerciseKind::kReach;
        t.level = 1 + i;
        t.success = true;
        t.movement_time_s = 3.0 - i;
        db.add_trials(session_[i], {t});
      }
    });
    ClinicApi api;
    api.store = store_;
    api.live_patient = "P1";
    api.live_status = [this]() -> std::optional<json> {
      if (!running_) return std::nullopt;
      return json{{"now", {{"exercise", "reach"}}}};
    };
    api.instruct = [this](const std::string& text, const std::string& from) {
      if (!running_) return false;
      sent_.push_back(from + ": " + text);
      return true;
    };
    route_ = clinic_api_route(std::move(api));
  }

  ApiResponse call(const std::string& method, const std::string& path, const std::string& body = "",
                   Principal who = {Role::therapist, "dr-k", ""}) {
    auto answer = route_({method, path, body, std::move(who), path});
    EXPECT_TRUE(answer) << path << " is the clinic's";
    return answer.value_or(ApiResponse{0, ""});
  }
  json get_json(const std::string& path) {
    const ApiResponse r = call("GET", path);
    EXPECT_EQ(r.status, 200) << path << ": " << r.body;
    return json::parse(r.body);
  }
  std::vector<store::AuditEntry> audit() {
    return store_->with([](store::SessionStore& db) { return db.audit_log(); });
  }

  testing::TempDir dir_;
  std::shared_ptr<store::SharedStore> store_;
  std::int64_t session_[2]{};
  ApiRoute route_;
  bool running_ = true;
  std::vector<std::string> sent_;
};

TEST_F(ClinicApiTest, OnlyCliniciansAndOnlyItsOwnPaths) {
  EXPECT_FALSE(route_({"GET", "/api/trials", "", {Role::therapist, "dr-k", ""}, "/api/trials"}));
  EXPECT_FALSE(route_({"GET", "/api/clinical", "", {Role::therapist, "dr-k", ""}, "/api/clinical"}));
  const ApiResponse r = call("GET", "/api/clinic/patients", "", {Role::patient, "home", "P1"});
  EXPECT_EQ(r.status, 403);
  EXPECT_NE(r.body.find("for therapists"), std::string::npos) << r.body;
  EXPECT_EQ(call("GET", "/api/clinic/patients", "", {Role::admin, "adm", ""}).status, 200);
  EXPECT_EQ(call("GET", "/api/clinic/nothing").status, 404);
  EXPECT_EQ(get_json("/api/clinic/me"),
            json({{"label", "dr-k"}, {"role", "therapist"}, {"no_live_session", ""}}));
  EXPECT_EQ(call("GET", "/api/clinic/patients/P9/progress").status, 404);
  EXPECT_EQ(call("GET", "/api/clinic/patients/bad%20code/progress").status, 400);
  EXPECT_EQ(call("POST", "/api/clinic/patients", "{}").status, 405);
  EXPECT_EQ(call("GET", "/api/clinic/sessions/abc/trials").status, 400);
  EXPECT_EQ(call("GET", "/api/clinic/sessions/999/trials").status, 404);
}

TEST_F(ClinicApiTest, PatientsProgressSessionsAndTrialsAreAudited) {
  const json list = get_json("/api/clinic/patients");
  ASSERT_EQ(list["patients"].size(), 2u);
  EXPECT_EQ(list["patients"][0]["code"], "P1");
  EXPECT_EQ(list["patients"][0]["sessions"], 2);
  EXPECT_EQ(list["patients"][0]["live"], true);
  EXPECT_EQ(list["patients"][1]["last_session_at"], nullptr);
  const json progress = get_json("/api/clinic/patients/P1/progress");
  ASSERT_EQ(progress["rows"].size(), 2u);
  EXPECT_EQ(progress["rows"][1]["session"], session_[1]);
  EXPECT_EQ(progress["rows"][1]["max_level"], 2);
  EXPECT_DOUBLE_EQ(progress["rows"][0]["means"]["movement_time_s"].get<double>(), 3.0);
  EXPECT_TRUE(progress["rows"][0]["means"]["sparc"].is_null());
  EXPECT_EQ(progress["metrics"].size(), train::metric_columns().size());
  const json sessions = get_json("/api/clinic/patients/P1/sessions");
  ASSERT_EQ(sessions["sessions"].size(), 2u);
  EXPECT_EQ(sessions["sessions"][0]["trials"], 1);
  const json trials = get_json("/api/clinic/sessions/" + std::to_string(session_[0]) + "/trials");
  EXPECT_EQ(trials["session"]["patient"], "P1");
  ASSERT_EQ(trials["trials"].size(), 1u);
  EXPECT_EQ(trials["trials"][0]["exercise"], "reach");
  const auto log = audit();
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[0].action, "read trials");
  EXPECT_EQ(log[0].patient, "P1");
  EXPECT_EQ(log[0].actor_label, "dr-k");
  EXPECT_EQ(log[0].actor_role, "therapist");
  EXPECT_EQ(log[1].action, "read sessions");
  EXPECT_EQ(log[2].action, "read progress");
  EXPECT_EQ(log[3].action, "list patients");
  // A refused request reads nothing and leaves no line.
  call("GET", "/api/clinic/patients/P1/progress", "", {Role::patient, "home", "P1"});
  EXPECT_EQ(audit().size(), 4u);
}

TEST_F(ClinicApiTest, NotesReadAndWrite) {
  EXPECT_EQ(call("POST", "/api/clinic/patients/P1/notes", R"({"text":"good range"})").status, 200);
  EXPECT_EQ(call("POST", "/api/clinic/patients/P1/notes",
                 R"({"text":"about s1","session":)" + std::to_string(session_[0]) + "}")
                .status,
            200);
  EXPECT_EQ(call("POST", "/api/clinic/patients/P1/notes", R"({"text":""})").status, 400);
  EXPECT_EQ(call("POST", "/api/clinic/patients/P1/notes", R"({"txt":"x"})").status, 400);
  EXPECT_EQ(call("POST", "/api/clinic/patients/P2/notes",
                 R"({"text":"x","session":)" + std::to_string(session_[0]) + "}")
                .status,
            404);
  const json notes = get_json("/api/clinic/patients/P1/notes");
  ASSERT_EQ(notes["notes"].size(), 2u);
  EXPECT_EQ(notes["notes"][0]["author"], "dr-k");
  EXPECT_EQ(notes["notes"][1]["session"], session_[0]);
  EXPECT_EQ(audit()[0].action, "read notes");
  EXPECT_EQ(audit()[1].action, "write note");
}

TEST_F(ClinicApiTest, PlanIsValidatedAndPrescribed) {
  json plan = get_json("/api/clinic/patients/P1/plan");
  EXPECT_TRUE(plan["pending"].is_null());
  EXPECT_EQ(plan["last_played"]["rest_s"], 2);
  EXPECT_FALSE(plan["default"]["exercises"].empty());
  const ApiResponse bad = call("PUT", "/api/clinic/patients/P1/plan",
                               R"({"exercises":[{"exercise":"reach","level":99}]})");
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.body.find("exercises[0].level"), std::string::npos) << bad.body;
  EXPECT_EQ(call("PUT", "/api/clinic/patients/P1/plan", "not json").status, 400);
  EXPECT_EQ(call("PUT", "/api/clinic/patients/P9/plan", R"({"exercises":[]})").status, 404);
  const ApiResponse good = call("PUT", "/api/clinic/patients/P1/plan",
                                R"({"exercises":[{"exercise":"reach","level":3,"repetitions":4}]})");
  ASSERT_EQ(good.status, 200) << good.body;
  plan = get_json("/api/clinic/patients/P1/plan");
  EXPECT_EQ(plan["pending"]["author"], "dr-k");
  EXPECT_EQ(plan["pending"]["plan"]["exercises"][0]["repetitions"], 4);
  EXPECT_EQ(plan["pending"]["plan"]["exercises"][0]["level"], 3);
  store_->with([](store::SessionStore& db) {
    const auto p = db.pending_plan("P1");
    ASSERT_TRUE(p);
    // Stored as plan_to_json writes it: parses back to the same plan.
    EXPECT_EQ(train::parse_plan(p->plan_json).exercises.at(0).repetitions, 4);
  });
}

TEST_F(ClinicApiTest, LiveStatusAndInstruction) {
  json live = get_json("/api/clinic/live");
  EXPECT_EQ(live["patient"], "P1");
  EXPECT_EQ(live["running"], true);
  EXPECT_EQ(live["training"]["now"]["exercise"], "reach");
  EXPECT_EQ(call("POST", "/api/clinic/live/instruction", R"({"text":"  Slower, please  "})").status,
            200);
  ASSERT_EQ(sent_.size(), 1u);
  EXPECT_EQ(sent_[0], "dr-k: Slower, please");
  EXPECT_EQ(call("POST", "/api/clinic/live/instruction",
                 json{{"text", std::string(kMaxInstructionChars + 1, 'x')}}.dump())
                .status,
            400);
  EXPECT_EQ(call("POST", "/api/clinic/live/instruction", R"({"text":"a\u0007b"})").status, 400);
  EXPECT_EQ(call("POST", "/api/clinic/live/instruction", R"({"text":"   "})").status, 400);
  EXPECT_EQ(call("GET", "/api/clinic/live/instruction").status, 405);
  EXPECT_EQ(audit()[0].action, "send instruction");
  EXPECT_EQ(audit()[0].detail, "Slower, please");
  running_ = false;
  live = get_json("/api/clinic/live");
  EXPECT_EQ(live["running"], false);
  EXPECT_EQ(call("POST", "/api/clinic/live/instruction", R"({"text":"hello"})").status, 409);
  EXPECT_EQ(sent_.size(), 1u);
}

// The clinic server mounts the API without a live session: the dashboard is told so plainly.
TEST_F(ClinicApiTest, ClinicServerSaysItHasNoLiveSession) {
  ClinicApi api;
  api.store = store_;
  api.no_live_session = "no live session on the clinic server";
  route_ = clinic_api_route(std::move(api));
  EXPECT_EQ(get_json("/api/clinic/me")["no_live_session"], "no live session on the clinic server");
  const json live = get_json("/api/clinic/live");
  EXPECT_EQ(live["running"], false);
  EXPECT_TRUE(live["patient"].is_null());
  EXPECT_EQ(live["note"], "no live session on the clinic server");
  const ApiResponse r = call("POST", "/api/clinic/live/instruction", R"({"text":"hello"})");
  EXPECT_EQ(r.status, 409);
  EXPECT_NE(r.body.find("no live session on the clinic server"), std::string::npos) << r.body;
  EXPECT_EQ(get_json("/api/clinic/patients")["live_patient"], "");
  EXPECT_TRUE(audit().empty() || audit()[0].action == "list patients");
}

TEST(StoreAuthenticator, LooksUpHashesCachesAndForgetsRevokedTokens) {
  testing::TempDir dir;
  auto shared = std::make_shared<store::SharedStore>((dir / "auth.db").string());
  std::string therapist, patient;
  shared->with([&](store::SessionStore& db) {
    store::Patient p;
    p.code = "P1";
    db.add_patient(p);
    therapist = db.add_token("therapist", "dr-k");
    patient = db.add_token("patient", "home-P1", "P1");
  });
  StoreAuthenticator cached(shared, std::chrono::hours(1));
  const auto who = cached(therapist);
  ASSERT_TRUE(who);
  EXPECT_EQ(who->role, Role::therapist);
  EXPECT_EQ(who->label, "dr-k");
  EXPECT_TRUE(cached(therapist));
  EXPECT_EQ(cached.lookups(), 1u);
  const auto p = cached(patient);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->role, Role::patient);
  EXPECT_EQ(p->patient_code, "P1");
  EXPECT_FALSE(cached("not-a-token-not-a-token"));
  EXPECT_FALSE(cached(""));
  // Without a cache a revoked token stops at once.
  StoreAuthenticator fresh(shared, std::chrono::milliseconds(0));
  EXPECT_TRUE(fresh(therapist));
  shared->with([](store::SessionStore& db) { db.revoke_token("dr-k"); });
  EXPECT_FALSE(fresh(therapist));
}

}  // namespace
}  // namespace armtrack::live
