// offline::replay_session and its cache refuse what they cannot replay faithfully, with one line
// and the status the replay API answers: no session (404), a missing raw log (409), a raw log
// whose SHA-256 differs from the stored one, an IMU CSV session or a damaged log (422). A real
// session's replay is checked end to end in tests/integration/test_store_cli.cpp and
// tests/browser/replay.test.mjs.
#include <gtest/gtest.h>

#include <fstream>

#include "armtrack/offline/session_replay.hpp"
#include "testing.hpp"

namespace armtrack::offline {
namespace {

struct SessionReplayTest : ::testing::Test {
  testing::TempDir dir;
  std::string db = (dir / "armtrack.db").string();
  std::int64_t add(const std::filesystem::path& log, store::LogFormat format = store::LogFormat::kAtlog) {
    store::SessionStore s(db);
    if (!s.find_patient("P-1")) {
      store::Patient p;
      p.code = "P-1";
      s.add_patient(p);
    }
    store::NewSession n;
    n.patient = "P-1";
    n.source = "demo";
    n.plan_json = "{}";
    n.arm_config_json = "{}";
    n.raw_log = log;
    n.log_format = format;
    return s.begin_session(n);
  }
  int status_of(std::int64_t id) {
    store::SessionStore s(db);
    try {
      replay_session(s.session(id));
    } catch (const ReplayError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      message = e.what();
      return e.status();
    }
    return 200;
  }
  std::string message;
};

TEST_F(SessionReplayTest, AMissingRawLogIs409) {
  const auto id = add(dir / "gone.atlog");
  EXPECT_EQ(status_of(id), 409);
  EXPECT_EQ(message, "session " + std::to_string(id) + ": raw log " + (dir / "gone.atlog").string() +
                         " is missing; no replay");
}

TEST_F(SessionReplayTest, AChangedRawLogIs422AndNeverReplayed) {
  const auto log = dir / "a.atlog";
  std::ofstream(log) << "not the bytes that were recorded";
  const auto id = add(log);
  store::SessionStore(db).set_raw_log_sha256(id, std::string(64, 'a'));
  EXPECT_EQ(status_of(id), 422);
  EXPECT_NE(message.find("has SHA-256 "), std::string::npos) << message;
  EXPECT_NE(message.find("the session recorded aaaaaaaaaaaa…; no replay"), std::string::npos) << message;
}

TEST_F(SessionReplayTest, ADamagedLogOrAnImuCsvIs422) {
  const auto log = dir / "b.atlog";
  std::ofstream(log) << "garbage";
  EXPECT_EQ(status_of(add(log)), 422);
  EXPECT_NE(message.find("session "), std::string::npos);
  const auto csv = dir / "imu.csv";
  std::ofstream(csv) << "t\n0\n";
  EXPECT_EQ(status_of(add(csv, store::LogFormat::kImuCsv)), 422);
  EXPECT_NE(message.find("replay needs a live session's .atlog"), std::string::npos) << message;
}

TEST_F(SessionReplayTest, TheCacheAnswersLaterAndReportsErrors) {
  SessionReplayCache cache(db);
  const auto id = add(dir / "gone.atlog");
  EXPECT_EQ(cache.patient_of(id), "P-1");
  EXPECT_EQ(cache.patient_of(id + 100), std::nullopt);
  try {
    cache.find(id + 100);
    ADD_FAILURE() << "no error for an unknown session";
  } catch (const ReplayError& e) {
    EXPECT_EQ(e.status(), 404);
  }
  try {
    cache.get(id);
    ADD_FAILURE() << "no error for a missing raw log";
  } catch (const ReplayError& e) {
    EXPECT_EQ(e.status(), 409);
  }
  // The failure is not kept: asked again, it is tried again.
  EXPECT_EQ(cache.find(id), nullptr);
  try {
    cache.get(id);
    ADD_FAILURE();
  } catch (const ReplayError& e) {
    EXPECT_EQ(e.status(), 409);
  }
}

}  // namespace
}  // namespace armtrack::offline
