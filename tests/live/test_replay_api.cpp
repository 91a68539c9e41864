// The replay API route: who may read which session (403), the summary and its windows of frames
// in the stream's JSON, 202 while a replay is computed, the errors of a replay (409/422) and of
// a request (400/404/405) as one-line JSON.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "armtrack/live/replay_api.hpp"

namespace armtrack::live {
namespace {

using nlohmann::json;

/// Session 7 of patient P-1: 100 Hz, 3 s of frames with the hook moving 1 cm per second along x.
std::shared_ptr<SessionReplay> fake_replay() {
  auto r = std::make_shared<SessionReplay>();
  r->session = 7;
  r->patient = "P-1";
  r->started_at = "2024-05-01T10:00:00Z";
  r->rate_hz = 100;
  r->upper_arm_length_m = 0.31;
  r->forearm_length_m = 0.29;
  for (int i = 0; i <= 300; ++i) {
    LiveFrame f;
    f.seq = static_cast<std::uint64_t>(i);
    f.pose.t = 12.5 + i * 0.01;
    f.pose.hook = Vec3(0.01 * i * 0.01, 0.2, -0.5);
    r->frames.push_back(f);
  }
  return r;
}

struct ReplayApi : ::testing::Test {
  std::shared_ptr<SessionReplay> replay = fake_replay();
  bool ready = true;
  int status = 0;  // a ReplayError to throw, 0 none
  ApiRoute route = replay_route(
      {[](std::int64_t id) -> std::optional<std::string> {
         if (id == 7 || id == 8) return id == 7 ? "P-1" : "P-2";
         return std::nullopt;
       },
       [this](std::int64_t) -> std::shared_ptr<const SessionReplay> {
         if (status) throw ReplayError(status, "session 7: raw log x.atlog is missing; no replay");
         return ready ? replay : nullptr;
       }});

  ApiResponse get(const std::string& target, Role role = Role::therapist,
                  const std::string& patient = "", const std::string& method = "GET") {
    ApiRequest r;
    r.method = method;
    r.target = target;
    r.path = target.substr(0, target.find('?'));
    r.principal = {role, "test", patient};
    const auto a = route(r);
    EXPECT_TRUE(a.has_value()) << target;
    return a.value_or(ApiResponse{0, ""});
  }
};

TEST_F(ReplayApi, OtherPathsAreNotItsOwn) {
  ApiRequest r;
  r.method = "GET";
  r.path = r.target = "/api/trials";
  EXPECT_FALSE(route(r).has_value());
  r.path = r.target = "/api/replayx/7";
  EXPECT_FALSE(route(r).has_value());
}

TEST_F(ReplayApi, SummaryForClinicians) {
  for (Role role : {Role::therapist, Role::admin}) {
    const auto a = get("/api/replay/7", role);
    ASSERT_EQ(a.status, 200) << a.body;
    const json j = json::parse(a.body);
    EXPECT_EQ(j["session"], 7);
    EXPECT_EQ(j["patient"], "P-1");
    EXPECT_EQ(j["status"], "ready");
    EXPECT_EQ(j["frames"], 301);
    EXPECT_DOUBLE_EQ(j["t0_s"].get<double>(), 12.5);
    EXPECT_NEAR(j["duration_s"].get<double>(), 3.0, 1e-9);
    EXPECT_EQ(j["rate_hz"], 100.0);
    EXPECT_EQ(j["segments"]["forearm"]["length_m"], 0.29);
  }
}

TEST_F(ReplayApi, APatientReadsOnlyTheirOwnSessions) {
  EXPECT_EQ(get("/api/replay/7", Role::patient, "P-1").status, 200);
  EXPECT_EQ(get("/api/replay/8", Role::patient, "P-1").status, 403);
  EXPECT_EQ(get("/api/replay/7", Role::patient, "").status, 403);  // a token of no patient
  // An unknown session is 403 to a patient (no probing of ids), 404 to a therapist.
  EXPECT_EQ(get("/api/replay/9", Role::patient, "P-1").status, 403);
  EXPECT_EQ(get("/api/replay/9/frames", Role::patient, "P-1").status, 403);
  EXPECT_EQ(get("/api/replay/8/frames?from=0&to=1", Role::patient, "P-1").status, 403);
  const auto a = get("/api/replay/9");
  EXPECT_EQ(a.status, 404);
  EXPECT_EQ(json::parse(a.body)["error"], "no session 9");
}

TEST_F(ReplayApi, AWindowOfFramesInTheStreamJson) {
  const auto a = get("/api/replay/7/frames?from=1&to=1.5");
  ASSERT_EQ(a.status, 200) << a.body;
  const json j = json::parse(a.body);
  EXPECT_EQ(j["session"], 7);
  const auto& frames = j["frames"];
  ASSERT_EQ(frames.size(), 51u);  // replay times 1.00 … 1.50 s
  EXPECT_EQ(frames.front()["type"], "pose");
  EXPECT_EQ(frames.front()["seq"], 100);
  EXPECT_NEAR(frames.front()["t"].get<double>(), 13.5, 1e-9);
  EXPECT_NEAR(frames.back()["t"].get<double>(), 14.0, 1e-9);
  EXPECT_NEAR(frames.back()["joints"]["hook"][0].get<double>(), 0.015, 1e-12);
  EXPECT_EQ(frames.front()["latency_ms"], 0.0);
  // A window is capped; past the end it is empty; defaults: from 0, 10 s.
  const json all = json::parse(get("/api/replay/7/frames").body);
  EXPECT_EQ(all["frames"].size(), 301u);
  const json past = json::parse(get("/api/replay/7/frames?from=50&to=900").body);
  EXPECT_EQ(past["frames"].size(), 0u);
  EXPECT_DOUBLE_EQ(past["to_s"].get<double>(), 50 + kMaxReplayWindowS);
}

TEST_F(ReplayApi, SeekIndex) {
  EXPECT_EQ(replay->index_at(-1), 0u);
  EXPECT_EQ(replay->index_at(0), 0u);
  EXPECT_EQ(replay->index_at(1.234), 123u);
  EXPECT_EQ(replay->index_at(99), 300u);
}

TEST_F(ReplayApi, BadRequestsAndReplayErrors) {
  EXPECT_EQ(get("/api/replay/abc").status, 400);
  EXPECT_EQ(get("/api/replay/-3").status, 400);
  EXPECT_EQ(get("/api/replay/7/poses").status, 404);
  EXPECT_EQ(get("/api/replay/7/frames?from=x").status, 400);
  EXPECT_EQ(get("/api/replay/7/frames?from=3&to=1").status, 400);
  EXPECT_EQ(get("/api/replay/7/frames?from=nan").status, 400);
  EXPECT_EQ(get("/api/replay/7", Role::therapist, "", "PUT").status, 405);
  ready = false;
  const auto p = get("/api/replay/7");
  EXPECT_EQ(p.status, 202);
  EXPECT_EQ(json::parse(p.body)["status"], "preparing");
  for (int s : {409, 422}) {
    status = s;
    const auto a = get("/api/replay/7/frames?from=0&to=1");
    EXPECT_EQ(a.status, s);
    EXPECT_EQ(json::parse(a.body)["error"], "session 7: raw log x.atlog is missing; no replay");
    EXPECT_EQ(std::count(a.body.begin(), a.body.end(), '\n'), 1);
  }
}

}  // namespace
}  // namespace armtrack::live
