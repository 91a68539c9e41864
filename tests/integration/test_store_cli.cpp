// The session store from the command line: `patient add`, `train --patient` then `session
// list/show/export/rebuild`, `demo --patient` leaving a session whose trials a rebuild from the
// raw log reproduces, a kill -9 mid-session leaving a consistent database with the finished
// trials, and one-line errors for unknown patients, corrupt, locked and newer databases.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "armtrack/core/text_file.hpp"
#include "armtrack/offline/session_replay.hpp"
#include "armtrack/store/session_store.hpp"
#include "testing.hpp"

namespace armtrack {
namespace {

using testing::run_armtrack;
using testing::TempDir;
namespace fs = std::filesystem;

std::string q(const fs::path& p) {
  return "'" + p.string() + "'";
}

std::size_t count_lines(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

/// Everything but the lines starting with "train: " progress (\r-separated) — the CLI's result.
std::string without_progress(const std::string& out) {
  std::string r;
  std::stringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (line.find("\rtrain:") == std::string::npos && line.rfind("train:", 0) != 0) r += line + "\n";
  return r;
}

class StoreCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_ = std::make_unique<TempDir>();
    const auto r = run_armtrack("simulate --scenario training-session --seed 11 --output " +
                                sim_->path().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { sim_.reset(); }
  std::string db() const { return q(dir_ / "armtrack.db"); }
  testing::CommandResult arm(const std::string& args) const {
    return run_armtrack(args + " --db " + db());
  }
  std::string train_args(const std::string& patient, const fs::path& out) const {
    return "train --input " + q(*sim_ / "imu.csv") + " --config " + q(*sim_ / "arm.json") +
           " --plan " + q(*sim_ / "plan.json") + " --output " + q(out) + " --patient " + patient;
  }
  static std::unique_ptr<TempDir> sim_;
  TempDir dir_;
};
std::unique_ptr<TempDir> StoreCli::sim_;

TEST_F(StoreCli, TrainUnderAPatientThenListShowExportRebuild) {
  auto r = arm("patient add P-001 --side left --upper-arm 0.3 --forearm 0.28");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = arm("patient add P-001");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "armtrack patient: patient 'P-001' exists already\n");
  r = arm("patient add 'Jane Doe'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(count_lines(r.output), 1u) << r.output;

  r = arm(train_args("P-001", dir_ / "trials.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("patient P-001: session 1 stored"), std::string::npos) << r.output;

  r = arm("session list --patient P-001");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("P-001"), std::string::npos);
  EXPECT_NE(r.output.find("complete"), std::string::npos) << r.output;

  // The export is the trials CSV `armtrack train` wrote, byte for byte.
  const std::string csv = read_text_file(dir_ / "trials.csv");
  r = arm("session export 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, csv);
  r = arm("session export 1 --format json --output " + q(dir_ / "s.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(read_text_file(dir_ / "s.json"));
  EXPECT_EQ(j["patient"], "P-001");
  EXPECT_EQ(j["trials"].size(), 18u);
  EXPECT_EQ(j["seed"], 11);
  EXPECT_EQ(j["raw_log_sha256"], store::file_sha256(*sim_ / "imu.csv"));

  r = arm("session show 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("trials: 18 (15 successes)"), std::string::npos) << r.output;
  r = arm("patient show P-001");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("sessions: 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("open_to_width"), std::string::npos) << r.output;
  r = arm("patient note P-001 'more reach practice' --session 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(arm("patient show P-001").output.find("more reach practice"), std::string::npos);

  // Rebuilding from the recording gives the same trials.
  r = arm("session rebuild 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("18 trials (15 successes; 18 before)"), std::string::npos) << r.output;
  EXPECT_EQ(arm("session export 1").output, csv);

  // Unknown patient: refused before any work, nothing stored.
  r = arm(train_args("NOPE", dir_ / "t2.csv"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(without_progress(r.output),
            "armtrack train: no patient 'NOPE' (add it with `armtrack patient add NOPE`)\n");
  EXPECT_FALSE(fs::exists(dir_ / "t2.csv"));
  EXPECT_EQ(arm("session show 2").output, "armtrack session: no session 2\n");

  // A recording changed after it was stored: the rebuild refuses, the trials stay.
  fs::copy_file(*sim_ / "imu.csv", dir_ / "imu.csv");
  r = run_armtrack("train --input " + q(dir_ / "imu.csv") + " --config " + q(*sim_ / "arm.json") +
                   " --plan " + q(*sim_ / "plan.json") + " --output " + q(dir_ / "t3.csv") +
                   " --patient P-001 --db " + db());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ofstream(dir_ / "imu.csv", std::ios::app) << "\n";
  r = arm("session rebuild 2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("has SHA-256"), std::string::npos) << r.output;
  EXPECT_EQ(arm("session export 2").output, read_text_file(dir_ / "t3.csv"));
}

TEST_F(StoreCli, BadDatabasesGiveOneLine) {
  // Corrupt.
  std::ofstream(dir_ / "armtrack.db") << std::string(8192, '\x5a');
  auto r = arm("patient list");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("not an armtrack database or damaged"), std::string::npos) << r.output;
  fs::remove(dir_ / "armtrack.db");
  // Newer schema.
  ASSERT_EQ(arm("patient add P1").exit_code, 0);
  {
    auto db = store::open_sqlite((dir_ / "armtrack.db").string());
    db->exec("INSERT INTO schema_version (version, applied_at) VALUES (7, 'future')");
  }
  r = arm("patient list");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("schema version 7 is newer than this armtrack knows"), std::string::npos)
      << r.output;
  // Locked by another writer.
  fs::remove(dir_ / "armtrack.db");
  ASSERT_EQ(arm("patient add P1").exit_code, 0);
  auto holder = store::open_sqlite((dir_ / "armtrack.db").string());
  holder->begin();
  r = testing::run_command("ARMTRACK_DB_BUSY_TIMEOUT_MS=200 '" + testing::armtrack_exe().string() +
                           "' patient add P2 --db " + db());
  holder->rollback();
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("the database is locked by another program"), std::string::npos)
      << r.output;
  // Unknown patient for a live session: refused before it starts.
  r = arm("demo --patient NOPE --seconds 1 --http-port 0 --record-dir " + q(dir_ / "rec"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("no patient 'NOPE'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "rec"));
}

/// `armtrack demo ARGS` in the background, stdout and stderr to files.
pid_t start_demo(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  if (!std::freopen(err.c_str(), "w", stderr) || !std::freopen(out.c_str(), "w", stdout))
    ::_exit(126);
  std::vector<char*> argv{const_cast<char*>("armtrack"), const_cast<char*>("demo")};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execv(testing::armtrack_exe().c_str(), argv.data());
  ::_exit(127);
}

/// Trials stored so far in the first session (0 while there is none or the file is busy).
std::size_t stored_trials(const std::string& db) {
  try {
    store::SessionStore s(db);
    const auto sessions = s.sessions();
    return sessions.empty() ? 0 : s.trials(sessions[0].id).size();
  } catch (const std::exception&) {
    return 0;
  }
}

/// Waits (up to 90 s) for the demo's first stored trial; returns how many there are.
std::size_t wait_for_a_trial(const std::string& db) {
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t n = 0;
  while (n == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(90)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    n = stored_trials(db);
  }
  return n;
}

/// A demo under a patient, with the patient's controls (next, pause, resume) and a "start" that
/// begins a second session: both stored, and rebuilt from the raw log to the same trials CSV.
TEST_F(StoreCli, DemoUnderAPatientStoresTrialsThatARebuildReproduces) {
  ASSERT_EQ(arm("patient add DEMO-1").exit_code, 0);
  const std::string dbfile = (dir_ / "armtrack.db").string();
  const std::string token = "store-test-token-0123";
  const pid_t pid = start_demo({"--patient", "DEMO-1", "--db", dbfile, "--http-port", "0",
                                "--token", token, "--seconds", "75", "--record-dir", (dir_ / "rec").string()},
                               dir_ / "demo.out", dir_ / "demo.err");
  ASSERT_GT(pid, 0);
  ASSERT_GE(wait_for_a_trial(dbfile), 1u) << read_text_file(dir_ / "demo.err");
  std::string viewer = read_text_file(dir_ / "demo.out");
  viewer = viewer.substr(0, viewer.find('\n'));  // "viewer: http://127.0.0.1:PORT/?token=…"
  const std::string base = viewer.substr(viewer.find("http://"));
  const std::string origin = base.substr(0, base.find("/?"));
  auto control = [&](const std::string& action) {
    const auto r = testing::run_command(
        "curl -s -X POST -H 'Content-Type: application/json' -d '{\"action\":\"" + action +
        "\"}' '" + origin + "/api/control?token=" + token + "'");
    EXPECT_NE(r.output.find("\"ok\":true"), std::string::npos) << action << ": " << r.output;
  };
  control("next");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  control("pause");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  control("resume");
  std::this_thread::sleep_for(std::chrono::seconds(8));
  control("start");
  int status = 0;  // --seconds ends it
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text_file(dir_ / "demo.err");
  EXPECT_NE(read_text_file(dir_ / "demo.err").find("patient DEMO-1: session 2 stored"),
            std::string::npos);

  store::SessionStore db(dbfile);
  const auto sessions = db.sessions("DEMO-1");
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[0].status, "restarted");
  EXPECT_EQ(sessions[1].status, "stopped");
  EXPECT_EQ(sessions[1].live_session, 2);
  EXPECT_EQ(sessions[0].log_to_s, sessions[1].log_from_s);
  EXPECT_EQ(sessions[0].raw_log, sessions[1].raw_log);
  const fs::path log = sessions[0].raw_log;
  EXPECT_EQ(log.extension(), ".atlog");
  EXPECT_EQ(log.filename().string().find("DEMO"), std::string::npos);  // named by time
  EXPECT_EQ(sessions[0].raw_log_sha256, store::file_sha256(log));
  EXPECT_FALSE(std::isnan(sessions[0].calibrated_at_s));
  EXPECT_GE(sessions[0].trials, 2);
  const auto controls = db.controls(sessions[0].id);
  ASSERT_EQ(controls.size(), 3u);
  EXPECT_EQ(controls[0].action, "next");
  EXPECT_EQ(controls[2].action, "resume");
  for (const auto& s : sessions) {
    const std::string id = std::to_string(s.id);
    const std::string live_csv = arm("session export " + id).output;
    const auto rebuilt = arm("session rebuild " + id);
    ASSERT_EQ(rebuilt.exit_code, 0) << rebuilt.output;
    EXPECT_EQ(arm("session export " + id).output, live_csv) << "session " << id;
  }

  // The replay and the exports of the second session: its window of the shared log, through
  // the tracker again. BVH frames = .mot/.sto rows = the replay's frames, at the log's poses.
  offline::SessionReplayCache cache(dbfile);
  const auto replay = cache.get(sessions[1].id);
  ASSERT_GT(replay->frames.size(), 500u);
  EXPECT_GT(replay->t0(), sessions[1].log_from_s);
  EXPECT_EQ(replay->patient, "DEMO-1");
  // The two sessions' windows of the shared log follow each other; their poses are the log's.
  const auto first = cache.get(sessions[0].id);
  EXPECT_LE(first->frames.back().pose.t, sessions[0].log_to_s);
  EXPECT_LT(first->frames.back().pose.t, replay->frames.front().pose.t);
  EXPECT_EQ(first->frames.front().seq, 0u);
  EXPECT_EQ(replay->frames.front().seq, 0u);
  // A cache of one frame keeps only the replay asked last.
  offline::SessionReplayCache small(dbfile, 1);
  EXPECT_EQ(small.get(sessions[0].id)->frames.size(), first->frames.size());
  EXPECT_EQ(small.get(sessions[1].id)->frames.size(), replay->frames.size());
  EXPECT_NE(small.find(sessions[1].id), nullptr);
  EXPECT_EQ(small.find(sessions[0].id), nullptr);  // evicted: computed again
  const std::string id = std::to_string(sessions[1].id);
  const std::string n = std::to_string(replay->frames.size());
  for (const char* format : {"bvh", "mot", "sto", "html"}) {
    const auto r = arm("session export " + id + " --format " + format + " --output " +
                       q(dir_ / ("s." + std::string(format))));
    ASSERT_EQ(r.exit_code, 0) << format << ": " << r.output;
  }
  const std::string bvh = read_text_file(dir_ / "s.bvh");
  EXPECT_NE(bvh.find("\nFrames: " + n + "\n"), std::string::npos);
  EXPECT_NE(read_text_file(dir_ / "s.mot").find("\nnRows=" + n + "\n"), std::string::npos);
  EXPECT_EQ(count_lines(read_text_file(dir_ / "s.sto")), replay->frames.size() + 6);
  const std::string html = read_text_file(dir_ / "s.html");
  EXPECT_NE(html.find("patient DEMO-1"), std::string::npos);
  EXPECT_NE(html.find("elbow flexion (deg)"), std::string::npos);
  // The output guard: never the database.
  auto r = arm("session export " + id + " --format bvh --output " + q(dbfile));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // A changed raw log: refused with one line, nothing written; the report says why it has no plot.
  fs::copy_file(log, dir_ / "log.keep");
  { std::ofstream(log, std::ios::app) << "x"; }
  r = arm("session export " + id + " --format bvh --output " + q(dir_ / "changed.bvh"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(count_lines(r.output), 1u) << r.output;
  EXPECT_NE(r.output.find("; no replay"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "changed.bvh"));
  fs::remove(log);
  r = arm("session export " + id + " --format mot");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("is missing; no replay"), std::string::npos) << r.output;
  r = arm("session export " + id + " --format html --output " + q(dir_ / "nolog.html"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(read_text_file(dir_ / "nolog.html").find("Not plotted: session " + id), std::string::npos);
  fs::rename(dir_ / "log.keep", log);
}

/// kill -9 in the middle of a live session: the database opens, passes its integrity check and
/// holds every trial that had ended.
TEST_F(StoreCli, AKillMidSessionKeepsTheFinishedTrials) {
  ASSERT_EQ(arm("patient add K1").exit_code, 0);
  const std::string dbfile = (dir_ / "armtrack.db").string();
  const pid_t pid = start_demo({"--patient", "K1", "--db", dbfile, "--http-port", "0",
                                "--record-dir", (dir_ / "rec").string()},
                               "/dev/null", dir_ / "demo.log");
  ASSERT_GT(pid, 0);
  // The first trial ends about 30 s in; kill a little after it, in the middle of the next.
  const std::size_t stored = wait_for_a_trial(dbfile);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_GE(stored, 1u) << read_text_file(dir_ / "demo.log");

  store::SessionStore db(dbfile);
  EXPECT_EQ(db.database().query("PRAGMA integrity_check")[0].text(0), "ok");
  const auto s = db.sessions("K1");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].status, "running");  // it never ended
  EXPECT_TRUE(s[0].raw_log_sha256.empty());
  const auto trials = db.trials(s[0].id);
  ASSERT_GE(trials.size(), stored);
  for (std::size_t i = 0; i < trials.size(); ++i) EXPECT_EQ(trials[i].trial, static_cast<int>(i) + 1);
  // The raw log (cut off by the kill) rebuilds at least those trials, the same ones.
  const auto r = arm("session rebuild " + std::to_string(s[0].id));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rebuilt = db.trials(s[0].id);
  ASSERT_GE(rebuilt.size(), trials.size());
  for (std::size_t i = 0; i < trials.size(); ++i)
    EXPECT_EQ(rebuilt[i].to_csv_row(), trials[i].to_csv_row());
  EXPECT_EQ(db.session(s[0].id).raw_log_sha256, store::file_sha256(s[0].raw_log));
}

}  // namespace
}  // namespace armtrack
