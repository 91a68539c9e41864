// `armtrack sync --to https://HOST:PORT --token T`: uploads every finished session of the home
// store the clinic server has not acknowledged (docs/clinic.md) — resumable, retried with backoff
// while offline, its queue state in the store; then fetches the plans a therapist prescribed at
// the clinic into the home store; `--status` lists the queue.
#include <chrono>
#include <cstdio>
#include <memory>

#include "armtrack/app/command.hpp"
#include "armtrack/app/store_options.hpp"
#include "armtrack/app/sync_options.hpp"
#include "armtrack/store/sync_store.hpp"
#include "armtrack/sync/https_client.hpp"

namespace armtrack::app {
namespace {

struct SyncCommand {
  SyncFlags flags;
  std::string db;
  std::size_t chunk_kib = 256;
  double give_up_after_s = 300;
  bool retry_failed = false;
  bool status = false;
  bool quiet = false;
};

int run_status(const SyncCommand& c) {
  const std::string remote = sync::parse_remote_url(c.flags.to).text();
  store::SessionStore db(db_location(c.db));
  store::SyncStore q(db);
  std::printf("%-8s %-10s %14s %8s %-20s %s\n", "session", "status", "bytes_acked", "attempts",
              "acked_at", "last_error");
  for (const auto& s : db.sessions()) {
    if (s.status == "running" || s.raw_log_sha256.empty()) continue;
    const store::SyncState st = q.state(s.id, remote);
    std::printf("%-8lld %-10s %14lld %8d %-20s %s\n", static_cast<long long>(s.id),
                st.status.c_str(), static_cast<long long>(st.bytes_acked), st.attempts,
                st.acked_at.empty() ? "-" : st.acked_at.c_str(),
                st.last_error.empty() ? "-" : st.last_error.c_str());
  }
  return 0;
}

int run_sync(const SyncCommand& c) {
  if (c.flags.to.empty()) throw UsageError("give --to https://HOST[:PORT]");
  if (c.status) return run_status(c);
  sync::UploadOptions u = sync_upload_options(c.flags, "");
  if (c.chunk_kib < 4 || c.chunk_kib > 4096) throw UsageError("--chunk must be 4..4096 KiB");
  u.chunk_bytes = c.chunk_kib * 1024;
  u.give_up_after = std::chrono::milliseconds(static_cast<long long>(c.give_up_after_s * 1000));
  u.retry_failed = c.retry_failed;
  u.stop = [] { return interrupted(); };
  u.log = [](const std::string& line) { std::fprintf(stderr, "armtrack sync: %s\n", line.c_str()); };
  using Clock = std::chrono::steady_clock;
  auto last_print = Clock::now() - std::chrono::hours(1);
  const auto t0 = Clock::now();
  if (!c.quiet) {
    u.progress = [&](const sync::UploadProgress& p) {
      const auto now = Clock::now();
      if (now - last_print < std::chrono::seconds(2) && p.bytes_acked < p.bytes_total) return;
      last_print = now;
      const double s = std::chrono::duration<double>(now - t0).count();
      std::fprintf(stderr, "armtrack sync: session %lld: %.1f of %.1f MB (%.0f%%), %.2f MB/s\n",
                   static_cast<long long>(p.session), p.bytes_acked / 1e6, p.bytes_total / 1e6,
                   100.0 * static_cast<double>(p.bytes_acked) / static_cast<double>(p.bytes_total),
                   s > 0 ? p.bytes_acked / 1e6 / s : 0.0);
    };
  }
  store::SessionStore db(db_location(c.db));
  const sync::SyncReport r = sync::sync_sessions(db, u);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf(
      "sync: %d stored, %d already there, %d failed, %d left; %lld bytes sent (%lld acknowledged) "
      "in %.1f s over %d connections; %d new plans from the clinic\n",
      r.stored, r.already, r.failed, r.left, static_cast<long long>(r.bytes_sent),
      static_cast<long long>(r.bytes_acked), s, r.connections, r.plans);
  if (r.left > 0) {
    std::fprintf(stderr, "armtrack sync: %d sessions still queued (%s); run sync again\n", r.left,
                 r.error.c_str());
    return 1;
  }
  if (r.plans_failed)
    std::fprintf(stderr, "armtrack sync: a plan from the clinic was not fetched (%s); run sync again\n",
                 r.error.c_str());
  return r.failed > 0 || r.plans_failed ? 1 : 0;
}

const Registration reg{
    "sync", "Upload finished sessions to the clinic server (HTTPS, resumable) and fetch the plans prescribed there",
    [](CLI::App& sub) {
      auto c = std::make_shared<SyncCommand>();
      add_sync_options(sub, c->flags, "");
      add_db_option(sub, c->db);
      sub.add_option("--chunk", c->chunk_kib, "Upload chunk, KiB (what a dropped link resends)")
          ->capture_default_str();
      sub.add_option("--give-up-after", c->give_up_after_s,
                     "Seconds without progress (clinic unreachable) before stopping; the queue "
                     "stays for the next run (0: retry forever)")
          ->capture_default_str();
      sub.add_flag("--retry-failed", c->retry_failed,
                   "Also retry sessions given up on before (a refused or damaged log)");
      sub.add_flag("--status", c->status, "List the queue (per session: status, bytes acknowledged, last error)");
      sub.add_flag("--quiet", c->quiet, "No progress lines");
      return [c] { return run_sync(*c); };
    }};

}  // namespace
}  // namespace armtrack::app
