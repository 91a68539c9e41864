// `armtrack clinic serve`, `demo --sync-to` and `armtrack sync` end to end (docs/clinic.md): a
// demo session of a patient is uploaded to the clinic when the run ends (the home system's token
// is a patient token of the clinic store), a second `sync` sends nothing, the clinic stores the
// log under its SHA-256, an untrusted certificate is refused with one line; then a therapist's
// token of the clinic store sees the patient, its progress and the replay of the uploaded log on
// the clinic's dashboard API, a patient's token gets 403 on the dashboard, none 401; a plan the
// therapist writes there reaches the home store with the next sync and the next `demo
// --patient` plays it. And the TLS
// rule (docs/access.md): servers off loopback without TLS, plain-HTTP sync and plain MQTT to
// another host are refused with one line.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "armtrack/store/session_store.hpp"
#include "armtrack/sync/https_client.hpp"
#include "sync/sync_fixture.hpp"
#include "testing.hpp"

namespace armtrack {
namespace {

using testing::run_armtrack;

std::string q(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// `token add …` on `db`: the token (the first line; the second is the stderr note).
std::string add_token(const std::filesystem::path& db, const std::string& args) {
  const auto r = run_armtrack("token add " + args + " --db " + q(db));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string t = r.output.substr(0, r.output.find('\n'));  // stdout comes first
  EXPECT_EQ(t.size(), 48u) << r.output;
  return t;
}

TEST(SyncCli, DemoUploadsItsSessionToTheClinicOnceAndTheTherapistSeesIt) {
  testing::TempDir dir;
  testing::make_certificate(dir.path());
  const auto clinic_db = dir / "clinic.db";
  const auto home_db = dir / "home.db";
  // The clinic's store: the patient, its home system's token, a therapist's token.
  ASSERT_EQ(run_armtrack("patient add P-7 --side left --db " + q(clinic_db)).exit_code, 0);
  const std::string token = add_token(clinic_db, "--role patient --patient P-7 --label home-P-7");
  const std::string therapist = add_token(clinic_db, "--role therapist --label dr-k");
  // The clinic in the background; its pid and port from its output.
  const auto out = dir / "clinic.out";
  const auto started = testing::run_command(
      q(testing::armtrack_exe()) + " clinic serve --db " + q(clinic_db) + " --port 0 --tls-cert " +
      q(dir / "cert.pem") + " --tls-key " + q(dir / "key.pem") + " --data-dir " +
      q(dir / "clinic-data") + " --seconds 120 >" + q(out) + " 2>&1 & echo $!");
  const pid_t clinic_pid = std::stoi(started.output);
  std::smatch m;
  std::string text;
  for (int i = 0; i < 200; ++i) {
    text = read_all(out);
    if (std::regex_search(text, m, std::regex(R"(clinic: https://127\.0\.0\.1:(\d+)/)"))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_FALSE(m.empty()) << text;
  const std::string url = "https://127.0.0.1:" + m[1].str();

  ASSERT_EQ(run_armtrack("patient add P-7 --db " + q(home_db)).exit_code, 0);
  const auto demo = run_armtrack("demo --patient P-7 --db " + q(home_db) +
                                 " --http-port 0 --seconds 6 --record-dir " + q(dir / "rec") +
                                 " --sync-to " + url + " --sync-token " + token + " --sync-ca " +
                                 q(dir / "cert.pem"));
  EXPECT_EQ(demo.exit_code, 0) << demo.output;
  EXPECT_NE(demo.output.find("sync: 1 stored"), std::string::npos) << demo.output;

  // `armtrack sync` with the home token: exit 0 and its summary line starting with `says`.
  auto sync_says = [&](const std::string& says) {
    const auto r = run_armtrack("sync --to " + url + " --token " + token + " --ca " +
                                q(dir / "cert.pem") + " --db " + q(home_db));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("sync: " + says + ", 0 already there, 0 failed, 0 left; 0 bytes sent"),
              std::string::npos)
        << r.output;
  };
  sync_says("0 stored");
  const auto status = run_armtrack("sync --to " + url + " --status --db " + q(home_db));
  EXPECT_NE(status.output.find(" done "), std::string::npos) << status.output;

  // A second session of the demo's raw log, with trials (a 6 s demo finishes none): uploaded
  // below without its log, which the clinic has.
  store::SessionStore home(home_db.string());
  {
    const store::SessionRecord first = home.sessions("P-7").at(0);
    store::NewSession next = first;  // the same run's log and arm.json: replayable
    next.live_session = 2;
    next.started_at.clear();
    const std::int64_t id = home.begin_session(next);
    home.add_trials(id, {testing::trial(1), testing::trial(2), testing::trial(3)});
    home.end_session(id, "complete", first.log_to_s, first.raw_log_sha256);
  }
  // An untrusted certificate (no --ca): one line, exit 1.
  const auto refused = run_armtrack("sync --to " + url + " --token " + token + " --db " + q(home_db));
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("certificate is not trusted"), std::string::npos) << refused.output;
  const auto wrong = run_armtrack("sync --to " + url + " --token wrong-token-0123456789 --ca " +
                                  q(dir / "cert.pem") + " --db " + q(home_db));
  EXPECT_EQ(wrong.exit_code, 1) << wrong.output;
  EXPECT_NE(wrong.output.find("HTTP 401"), std::string::npos) << wrong.output;
  sync_says("1 stored");  // its log is at the clinic already

  // The therapist writes the next plan in the clinic's dashboard; the home system's next sync
  // fetches it into the home store (once: the sync after that fetches nothing new).
  sync::HttpsClient writer({sync::parse_remote_url(url), dir / "cert.pem", std::chrono::seconds(10), {}});
  const std::string next_plan =
      R"({"exercises":[{"exercise":"reach","level":3,"repetitions":2}]})";
  const auto put = writer.request("PUT", "/api/clinic/patients/P-7/plan", therapist, next_plan,
                                  "application/json");
  ASSERT_EQ(put.status, 200) << put.body;
  for (const char* plans : {"1 new plans", "0 new plans"}) {
    const auto r = run_armtrack("sync --to " + url + " --token " + token + " --ca " +
                                q(dir / "cert.pem") + " --db " + q(home_db));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(std::string(plans) + " from the clinic"), std::string::npos) << r.output;
  }
  ASSERT_EQ(home.prescribed_plans("P-7").size(), 1u);
  EXPECT_EQ(home.prescribed_plans("P-7")[0].author, "dr-k");

  // The therapist at the clinic: the dashboard API over the clinic's store, the replay from the
  // uploaded raw log.
  sync::HttpsClientOptions http;
  http.remote = sync::parse_remote_url(url);
  http.ca_file = dir / "cert.pem";
  sync::HttpsClient client(http);
  // The server closes a connection after refusing it (401/403): a new one for the next request.
  auto get = [&](const std::string& target, const std::string& with) {
    try {
      return client.request("GET", target, with);
    } catch (const sync::NetworkError&) {
      client.disconnect();
      return client.request("GET", target, with);
    }
  };
  auto r = get("/api/clinic/patients", therapist);
  ASSERT_EQ(r.status, 200) << r.body;
  auto body = nlohmann::json::parse(r.body);
  ASSERT_EQ(body["patients"].size(), 1u) << r.body;
  EXPECT_EQ(body["patients"][0]["code"], "P-7");
  EXPECT_EQ(body["patients"][0]["sessions"], 2);
  EXPECT_EQ(body["live_patient"], "");
  r = get("/api/clinic/patients/P-7/progress", therapist);
  ASSERT_EQ(r.status, 200) << r.body;
  body = nlohmann::json::parse(r.body);
  ASSERT_EQ(body["rows"].size(), 1u) << r.body;  // the session with trials
  const std::int64_t id = body["rows"][0]["session"];
  EXPECT_EQ(body["rows"][0]["trials"], 3) << r.body;
  EXPECT_NEAR(body["rows"][0]["means"]["movement_time_s"].get<double>(), 5.5 + 2.0 / 7.0, 1e-9);
  r = get("/api/clinic/live", therapist);
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.body.find("no live session on the clinic server"), std::string::npos) << r.body;
  // The replay: 202 while it is computed, then the summary with the frames' span.
  const std::string replay = "/api/replay/" + std::to_string(id);
  for (int i = 0; i < 200; ++i) {
    r = get(replay, therapist);
    if (r.status != 202) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(r.status, 200) << r.body;
  body = nlohmann::json::parse(r.body);
  EXPECT_EQ(body["patient"], "P-7") << r.body;
  EXPECT_GT(body["frames"].get<int>(), 100) << r.body;
  r = get(replay + "/frames?from=0&to=1", therapist);
  EXPECT_EQ(r.status, 200) << r.body.substr(0, 200);
  EXPECT_NE(r.body.find("\"pose\""), std::string::npos) << r.body.substr(0, 200);
  EXPECT_EQ(get(replay, token).status, 200);  // the patient's own session
  // The dashboard's page: the therapist's, not the home system's; nothing without a token.
  r = get("/dashboard.html", therapist);
  EXPECT_EQ(r.status, 200);
  EXPECT_NE(r.body.find("dashboard.js"), std::string::npos);
  EXPECT_EQ(get("/dashboard.html", token).status, 403);
  EXPECT_EQ(get("/api/clinic/patients", token).status, 403);
  EXPECT_EQ(get("/dashboard.html", "").status, 401);
  EXPECT_EQ(get("/api/clinic/patients", "").status, 401);
  // Revoked at the clinic: the home system's token stops (within the 5 s cache).
  ASSERT_EQ(run_armtrack("token revoke home-P-7 --db " + q(clinic_db)).exit_code, 0);
  int revoked = 0;
  for (int i = 0; i < 80 && revoked != 401; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    revoked = get("/api/sync/patients/P-7/logs/" + std::string(64, '0'), token).status;
  }
  EXPECT_EQ(revoked, 401);

  ::kill(clinic_pid, SIGINT);
  for (int i = 0; i < 100 && ::kill(clinic_pid, 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  store::SessionStore clinic(clinic_db.string());
  const auto sessions = clinic.sessions("P-7");
  ASSERT_EQ(sessions.size(), 2u);
  const auto home_sessions = home.sessions("P-7");
  EXPECT_EQ(sessions[0].raw_log_sha256, home_sessions[0].raw_log_sha256);
  EXPECT_EQ(store::file_sha256(sessions[0].raw_log), sessions[0].raw_log_sha256);
  // The stored path is the uploaded log's, absolute: replay and export work from any folder.
  EXPECT_TRUE(sessions[0].raw_log.is_absolute()) << sessions[0].raw_log;
  EXPECT_EQ(sessions[0].raw_log.parent_path(),
            std::filesystem::absolute(dir / "clinic-data" / "logs" / "P-7").lexically_normal());
  const auto bvh = run_armtrack("session export " + std::to_string(sessions[0].id) +
                                " --format bvh --db " + q(clinic_db) + " --output " +
                                q(dir / "s.bvh"));
  EXPECT_EQ(bvh.exit_code, 0) << bvh.output;
  EXPECT_TRUE(read_all(dir / "s.bvh").starts_with("HIERARCHY")) << bvh.output;
  EXPECT_EQ(clinic.trials(sessions[0].id).size(), home.trials(home_sessions[0].id).size());
  // The next home session plays the plan the therapist wrote at the clinic.
  const auto played = run_armtrack("demo --patient P-7 --db " + q(home_db) +
                                   " --http-port 0 --seconds 2 --record-dir " + q(dir / "rec"));
  EXPECT_EQ(played.exit_code, 0) << played.output;
  EXPECT_NE(played.output.find("prescribed by dr-k"), std::string::npos) << played.output;
  const auto taken = home.prescribed_plans("P-7").at(0);
  ASSERT_TRUE(taken.taken_by_session) << played.output;
  const auto plan_played = nlohmann::json::parse(home.session(*taken.taken_by_session).plan_json);
  EXPECT_EQ(plan_played["exercises"][0]["level"], 3) << plan_played.dump();
  EXPECT_EQ(plan_played["exercises"][0]["repetitions"], 2) << plan_played.dump();
  // Only codes and hashes in the clinic's file names.
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "clinic-data")) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "logs" || name == "incoming" || name == "P-7" ||
                name == sessions[0].raw_log_sha256 + ".atlog")
        << name;
  }
}

// What leaves the machine goes over TLS (docs/access.md, "TLS"): each refusal is one line, exit 2.
TEST(SyncCli, PlainTextOffTheMachineIsRefused) {
  testing::TempDir dir;
  auto refused = [](const std::string& args, const std::string& says) {
    const auto r = run_armtrack(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  };
  const std::string no_tls = "is reachable from the network: give --tls-cert and --tls-key";
  refused("demo --listen 0.0.0.0 --http-port 0 --seconds 1", no_tls);
  refused("serve --emulate --listen 192.0.2.1 --http-port 0 --seconds 1", no_tls);
  refused("clinic serve --listen 0.0.0.0 --port 0 --data-dir " + q(dir / "d") + " --db " +
              q(dir / "c.db") + " --seconds 1",
          no_tls);
  refused("sync --to http://clinic.example:8080 --token abcdefabcdefabcdef --db " + q(dir / "h.db"),
          "plain HTTP would send the token");
  refused("demo --http-port 0 --seconds 1 --mqtt 192.0.2.1:1883",
          "--mqtt 192.0.2.1 is another machine: give --mqtt-ca");
  // --insecure-http (a closed lab network) lets a plain server start, and says so.
  const auto lab = run_armtrack("demo --listen 0.0.0.0 --http-port 0 --seconds 1 --insecure-http "
                                "--record-dir " + q(dir / "rec"));
  EXPECT_EQ(lab.exit_code, 0) << lab.output;
  EXPECT_NE(lab.output.find("NO TLS, --insecure-http"), std::string::npos) << lab.output;
  // On loopback the clinic may run without TLS (behind a TLS proxy on the same host).
  const auto local = run_armtrack("clinic serve --port 0 --data-dir " + q(dir / "d") + " --db " +
                                  q(dir / "c.db") + " --seconds 0.5");
  EXPECT_EQ(local.exit_code, 0) << local.output;
  EXPECT_NE(local.output.find("clinic: http://127.0.0.1:"), std::string::npos) << local.output;
}

}  // namespace
}  // namespace armtrack
