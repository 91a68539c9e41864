// bench_sync: issue 14's sync target — a 1-hour session's raw log uploads from a home store to
// a clinic server (TLS, sync/clinic_api.hpp) through a TCP proxy that cuts every connection
// every 10 s and limits the link's rate (a home uplink). Checks: the upload completes, the
// clinic's copy has the session's SHA-256, one session is stored, and a second sync run sends
// 0 bytes and stores nothing. Figures: duration, cuts, reconnects, bytes resent, throughput.
// The raw log has valid records at the board link's byte rate (4 IMUs, 11 176 B/s), written
// with io::RawLogWriter. Exit 1 if a check fails. Results: bench/README.md, 'Clinic sync'.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "armtrack/store/sync_store.hpp"
#include "armtrack/sync/uploader.hpp"
#include "store/postgres_server.hpp"
#include "sync/drop_proxy.hpp"
#include "sync/sync_fixture.hpp"

namespace {

using namespace armtrack;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Clinic sync through a link that drops every few seconds"};
  double session_s = 3600, cut_s = 10, rate = 500e3;
  std::size_t chunk_kib = 256;
  bool postgres = false;
  app.add_option("--session", session_s, "Length of the recorded session, s")->capture_default_str();
  app.add_option("--cut-every", cut_s, "The proxy cuts every connection this often, s")->capture_default_str();
  app.add_option("--rate", rate, "Link rate each way, bytes/s (0: unlimited)")->capture_default_str();
  app.add_option("--chunk", chunk_kib, "Upload chunk, KiB")->capture_default_str();
  app.add_flag("--postgres", postgres, "Clinic store on a PostgreSQL server started here (else SQLite)");
  CLI11_PARSE(app, argc, argv);

  testing::TempDir dir;
  testing::make_certificate(dir.path());
  std::unique_ptr<testing::PostgresServer> pg;
  std::string clinic_db = (dir / "clinic.db").string();
  if (postgres) {
    std::string why;
    pg = testing::PostgresServer::start_new(true, why);
    if (!pg) {
      std::fprintf(stderr, "bench_sync: no PostgreSQL: %s\n", why.c_str());
      return 2;
    }
    clinic_db = pg->fresh_url();
  }
  auto t0 = Clock::now();
  const std::uint64_t bytes = testing::write_raw_log(dir / "session.atlog", session_s);
  const double gen_s = since(t0);
  store::SessionStore home((dir / "home.db").string());
  const std::int64_t id = testing::add_finished_session(home, "P-1", dir / "session.atlog", 50);
  const std::string sha = home.session(id).raw_log_sha256;
  std::printf("raw log: %.0f s session, %.1f MB (written in %.1f s), SHA-256 %s\n", session_s,
              static_cast<double>(bytes) / 1e6, gen_s, sha.substr(0, 16).c_str());

  const char* token = "bench-home-token-0123456789";
  testing::Clinic clinic(clinic_db, dir.path(), {{token, "P-1"}});
  testing::DropProxy proxy(clinic.port(),
                           std::chrono::milliseconds(static_cast<long long>(cut_s * 1000)), rate);
  sync::UploadOptions o;
  o.remote = "https://127.0.0.1:" + std::to_string(proxy.port());
  o.token = token;
  o.ca_file = dir / "cert.pem";
  o.chunk_bytes = chunk_kib * 1024;
  o.backoff_first = std::chrono::milliseconds(200);
  o.backoff_max = std::chrono::milliseconds(2000);
  o.give_up_after = std::chrono::milliseconds(120000);
  double last_print = 0;
  t0 = Clock::now();
  o.progress = [&](const sync::UploadProgress& p) {
    if (since(t0) - last_print < 10 && p.bytes_acked < p.bytes_total) return;
    last_print = since(t0);
    std::printf("  %6.1f s: %5.1f of %.1f MB\n", last_print, static_cast<double>(p.bytes_acked) / 1e6,
                static_cast<double>(p.bytes_total) / 1e6);
    std::fflush(stdout);
  };
  const sync::SyncReport r = sync::sync_sessions(home, o);
  const double upload_s = since(t0);
  const sync::SyncReport again = sync::sync_sessions(home, o);

  // What the server's last chunk costs its I/O thread: one SHA-256 of the whole log.
  t0 = Clock::now();
  (void)store::file_sha256(dir / "session.atlog");
  const double hash_s = since(t0);
  const auto there = clinic.store().sessions("P-1");
  const bool one = there.size() == 1;
  const std::string clinic_sha = one ? store::file_sha256(there[0].raw_log) : "";
  const bool complete = r.stored == 1 && r.left == 0 && r.failed == 0;
  const bool sha_ok = clinic_sha == sha;
  const bool nothing_twice = one && again.bytes_sent == 0 && again.stored + again.already == 0;
  const double resent = static_cast<double>(r.bytes_sent - r.bytes_acked);
  std::printf(
      "clinic store %s, link %.0f kB/s each way, cut every %.0f s, chunk %zu KiB\n"
      "upload: %.1f s, %d cuts, %d connections, %d retries; %.1f MB sent, %.2f MB resent "
      "(%.2f%%); throughput %.0f kB/s (%.0f%% of the link)\n"
      "checks: complete %s, clinic SHA-256 matches %s, stored once and second run sent %lld "
      "bytes %s\nSHA-256 of the log (the server's last chunk): %.0f ms\n",
      postgres ? "PostgreSQL" : "SQLite", rate / 1e3, cut_s, chunk_kib, upload_s, proxy.cuts(),
      r.connections, r.retries, static_cast<double>(r.bytes_sent) / 1e6, resent / 1e6,
      100.0 * resent / static_cast<double>(bytes), static_cast<double>(r.bytes_acked) / upload_s / 1e3,
      rate > 0 ? 100.0 * static_cast<double>(r.bytes_acked) / upload_s / rate : 0.0,
      complete ? "yes" : "NO", sha_ok ? "yes" : "NO", static_cast<long long>(again.bytes_sent),
      nothing_twice ? "yes" : "NO", hash_s * 1e3);
  if (!r.error.empty() && !complete) std::printf("error: %s\n", r.error.c_str());
  return complete && sha_ok && nothing_twice ? 0 : 1;
}
