// The replay of a stored session (docs/store.md, 'Replay'): its raw log through the live pose
// chain (live::replay_raw_log — decoder, device codec and arm::BoardTracker, as the live pipeline
// runs them; no stored poses) into the live stream's pose frames, times in s of device time; and
// the cache the replay API (live/replay_api.hpp) serves them from.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/live/replay_api.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::offline {

using live::ReplayError;
using live::SessionReplay;

/// Checks the raw log (present, SHA-256 as stored — a session still running, without one, is
/// replayed as it is) and replays it. Throws ReplayError (409, 422) with one line.
SessionReplay replay_session(const store::SessionRecord& session);

/// Replays computed once per session, on a worker thread, and kept (least recently used first
/// out) while their frames fit `max_frames`; seeks and windows then cost a lookup. A session still
/// running is replayed again when asked kRunningSessionRefresh after its last replay. Thread-safe.
inline constexpr std::chrono::seconds kRunningSessionRefresh{10};

class SessionReplayCache {
 public:
  /// `db_location`: as --db (store::SessionStore); opened on first use, on the caller's thread.
  explicit SessionReplayCache(std::string db_location, std::size_t max_frames = 720000);
  ~SessionReplayCache();
  SessionReplayCache(const SessionReplayCache&) = delete;
  SessionReplayCache& operator=(const SessionReplayCache&) = delete;

  /// The patient code of session `id`, nullopt when there is none.
  std::optional<std::string> patient_of(std::int64_t id);

  /// The replay of session `id` if computed; nullptr while it is being computed (started by the
  /// first call). Throws ReplayError (404 unknown session, 409, 422).
  std::shared_ptr<const SessionReplay> find(std::int64_t id);

  /// find() until ready (for commands and tests).
  std::shared_ptr<const SessionReplay> get(std::int64_t id);

  /// patient_of and find, for live::replay_route (the cache must outlive the route).
  live::ReplaySource source();

 private:
  struct Entry {
    std::int64_t id = 0;
    std::shared_future<std::shared_ptr<const SessionReplay>> result;
    /// A session still running (its raw log growing): computed again when asked after
    /// kRunningSessionRefresh.
    bool running = false;
    std::chrono::steady_clock::time_point made;
    std::shared_ptr<const SessionReplay> previous;  ///< served while `result` is computed
  };
  void launch(const store::SessionRecord& record,
              std::shared_ptr<const SessionReplay> previous);  // with mutex_ held
  store::SessionStore& store();  // with mutex_ held
  void evict();                  // with mutex_ held

  std::string db_location_;
  std::size_t max_frames_;
  std::mutex mutex_;
  std::unique_ptr<store::SessionStore> store_;
  std::list<Entry> entries_;  // most recently used first
};

}  // namespace armtrack::offline
