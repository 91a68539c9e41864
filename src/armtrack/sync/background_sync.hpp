// Clinic sync beside a live session (`serve`/`demo --sync-to`): a thread of its own, with its own
// store connection, uploads the queue (sync/uploader.hpp) at start — sessions of earlier runs —
// and again when kicked (a run's sessions are finished when its raw log closes, at its end).
// Tracking never waits for it; stopping waits a bounded time for a pass in progress.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "armtrack/sync/uploader.hpp"

namespace armtrack::sync {

class BackgroundSync {
 public:
  /// Starts the thread and a first pass. `db`: the home store's location.
  BackgroundSync(std::string db, UploadOptions options);
  ~BackgroundSync();
  BackgroundSync(const BackgroundSync&) = delete;
  BackgroundSync& operator=(const BackgroundSync&) = delete;

  /// Another pass soon (new sessions may have finished).
  void kick();
  /// One more pass, waited for up to `wait`; then the thread stops (a session cut short stays
  /// queued, resumable). Returns the last pass's report.
  SyncReport finish(std::chrono::milliseconds wait);

 private:
  void loop();

  std::string db_;
  UploadOptions options_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::uint64_t kicks_ = 1;   ///< passes asked for
  std::uint64_t passes_ = 0;  ///< passes finished (each covers the kicks before its start)
  SyncReport last_;
  std::thread thread_;
};

}  // namespace armtrack::sync
