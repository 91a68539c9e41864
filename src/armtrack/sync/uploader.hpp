// The home system's side of clinic sync (docs/clinic.md): uploads every finished session of the
// store that the clinic server has not acknowledged — offer, resume point, raw log in chunks,
// offer again — resuming where the server's copy ends, retrying with exponential backoff while
// the link is down, and keeping the queue's state in the store (store/sync_store.hpp). Then it
// fetches the plans a therapist prescribed at the clinic into the home store.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "armtrack/store/session_store.hpp"

namespace armtrack::sync {

struct UploadProgress {
  std::int64_t session = 0;      ///< home store id
  std::int64_t bytes_acked = 0;  ///< of the raw log, confirmed by the server
  std::int64_t bytes_total = 0;
};

struct UploadOptions {
  std::string remote;  ///< https://HOST[:PORT]
  std::string token;   ///< the home system's (patient) token
  std::filesystem::path ca_file;  ///< the clinic's certificate (or CA); empty: the system's CAs
  std::size_t chunk_bytes = 256 * 1024;
  std::chrono::milliseconds timeout{20000};  ///< per request (connect, each chunk)
  std::chrono::milliseconds backoff_first{500};
  std::chrono::milliseconds backoff_max{30000};
  /// Give up (the queue stays for the next run) after this long without progress; 0: never.
  std::chrono::milliseconds give_up_after{0};
  bool retry_failed = false;  ///< also sessions given up on before (status failed)
  std::function<bool()> stop;  ///< polled; true ends the run soon (the queue stays)
  std::function<void(const UploadProgress&)> progress;  ///< after each acknowledged chunk
  std::function<void(const std::string&)> log;           ///< one line per event
};

struct SyncReport {
  int stored = 0;            ///< sessions the server stored in this run
  int already = 0;           ///< sessions it had already
  int failed = 0;            ///< given up on (bad log, refused)
  int left = 0;              ///< still queued (offline, stopped)
  std::int64_t bytes_sent = 0;    ///< raw-log bytes put on the wire (chunks, resent ones too)
  std::int64_t bytes_acked = 0;   ///< raw-log bytes the server got in this run (the logs' sizes
                                  ///< less what it had at the start); sent − acked = resent
  int plans = 0;             ///< plans prescribed at the clinic newly stored at home
  bool plans_failed = false; ///< a plan could not be fetched (error says why); it stays there
  int connections = 0;       ///< TLS connections opened
  int retries = 0;           ///< failed attempts that were retried
  std::string error;         ///< why sessions are left or failed (one line); empty when all went
};

/// Uploads the queue once through, then fetches each home patient's newest plan prescribed at
/// the clinic (stored once as a prescribed plan, however often it arrives); returns when every session is stored or given up on, or the
/// link stayed down past give_up_after, or stop() — never throws for a network failure.
/// Throws UsageError for a bad URL, CertificateError (InputError) for an untrusted server and
/// InputError when the server refuses the token (401/403): retrying cannot help those.
SyncReport sync_sessions(store::SessionStore& home, const UploadOptions& options);

}  // namespace armtrack::sync
