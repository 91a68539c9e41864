// `armtrack clinic serve`, `demo --sync-to` and `armtrack sync` end to end (docs/clinic.md): a
// demo session of a patient is uploaded to the clinic when the run ends, a second `sync` sends
// nothing, the clinic stores the log under its SHA-256, and an untrusted certificate is refused
// with one line.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "armtrack/store/session_store.hpp"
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

TEST(SyncCli, DemoUploadsItsSessionToTheClinicOnce) {
  testing::TempDir dir;
  testing::make_certificate(dir.path());
  const std::string token = "home-token-for-P-7-abcdef0123";
  std::ofstream(dir / "home-tokens") << "# code token\nP-7 " << token << "\n";
  const auto clinic_db = dir / "clinic.db";
  const auto home_db = dir / "home.db";
  // The clinic in the background; its pid and port from its output.
  const auto out = dir / "clinic.out";
  const auto started = testing::run_command(
      q(testing::armtrack_exe()) + " clinic serve --db " + q(clinic_db) + " --port 0 --tls-cert " +
      q(dir / "cert.pem") + " --tls-key " + q(dir / "key.pem") + " --data-dir " +
      q(dir / "clinic-data") + " --home-tokens " + q(dir / "home-tokens") +
      " --seconds 120 >" + q(out) + " 2>&1 & echo $!");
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

  const auto again = run_armtrack("sync --to " + url + " --token " + token + " --ca " +
                                  q(dir / "cert.pem") + " --db " + q(home_db));
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("sync: 0 stored, 0 already there, 0 failed, 0 left; 0 bytes sent"),
            std::string::npos)
      << again.output;
  const auto status = run_armtrack("sync --to " + url + " --status --db " + q(home_db));
  EXPECT_NE(status.output.find(" done "), std::string::npos) << status.output;

  // An untrusted certificate (no --ca): one line, exit 1.
  store::SessionStore home(home_db.string());
  testing::write_raw_log(dir / "extra.atlog", 2);
  testing::add_finished_session(home, "P-7", dir / "extra.atlog", 1);
  const auto refused = run_armtrack("sync --to " + url + " --token " + token + " --db " + q(home_db));
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("certificate is not trusted"), std::string::npos) << refused.output;
  const auto wrong = run_armtrack("sync --to " + url + " --token wrong-token-0123456789 --ca " +
                                  q(dir / "cert.pem") + " --db " + q(home_db));
  EXPECT_EQ(wrong.exit_code, 1) << wrong.output;
  EXPECT_NE(wrong.output.find("HTTP 401"), std::string::npos) << wrong.output;

  ::kill(clinic_pid, SIGINT);
  for (int i = 0; i < 100 && ::kill(clinic_pid, 0) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  store::SessionStore clinic(clinic_db.string());
  const auto sessions = clinic.sessions("P-7");
  ASSERT_EQ(sessions.size(), 1u);
  const auto home_sessions = home.sessions("P-7");
  EXPECT_EQ(sessions[0].raw_log_sha256, home_sessions[0].raw_log_sha256);
  EXPECT_EQ(store::file_sha256(sessions[0].raw_log), sessions[0].raw_log_sha256);
  EXPECT_EQ(clinic.trials(sessions[0].id).size(), home.trials(home_sessions[0].id).size());
  // Only codes and hashes in the clinic's file names.
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "clinic-data")) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "logs" || name == "incoming" || name == "P-7" ||
                name == sessions[0].raw_log_sha256 + ".atlog")
        << name;
  }
}

}  // namespace
}  // namespace armtrack
