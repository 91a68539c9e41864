// The recording tap: the acquisition's raw bytes into the session's raw log and, for `armtrack
// record`, decoded into session.csv/.txt. See docs/acquisition.md, 'APIs for other modules'.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <atomic>
#include <memory>
#include <mutex>
#include <span>
#include <string>

#include "armtrack/io/recording.hpp"

namespace armtrack::io {

class Acquisition;
class RawLogWriter;

class RecordingTap {
 public:
  /// Raw log only; creates the file (throws InputError naming it).
  RecordingTap(const std::filesystem::path& log, SessionConfig config);
  /// Raw log at paths.log plus session.csv/.txt of at most `max_rows` rows (the log stops
  /// there too).
  RecordingTap(const SessionPaths& paths, SessionConfig config, std::uint64_t max_rows);
  ~RecordingTap();
  RecordingTap(const RecordingTap&) = delete;
  RecordingTap& operator=(const RecordingTap&) = delete;

  /// Records what `acq` reads from now on (sets its on_raw callback; host times count from
  /// here). The callback runs on the acquisition thread: close(), commit() and discard()
  /// only after acq.stop().
  void attach(Acquisition& acq);

  /// Rows decoded into session.csv so far (0 without them); may be read from any thread.
  std::uint64_t rows() const;
  /// The row limit is reached: nothing more is recorded.
  bool full() const;
  /// A write failed (disk full, file size limit, I/O error): nothing more is recorded, what
  /// was written stays whole (the raw log ends on its last whole record); the acquisition
  /// goes on. May be read from any thread.
  bool failed() const { return failed_.load(); }
  /// The failure, one line naming the file ("" while none).
  std::string error() const;
  /// Closes (syncs) the raw log.
  void close();
  /// Renames session.csv/.txt into place (no-op for a raw log only).
  void commit();
  /// Closes and deletes the raw log (nothing was recorded: the port did not open).
  void discard();

 private:
  void record(std::span<const std::uint8_t> bytes, std::chrono::steady_clock::time_point when,
              bool stream_start);

  std::filesystem::path log_path_;
  SessionConfig config_;
  Acquisition* acquisition_ = nullptr;
  std::unique_ptr<SessionDecoder> session_;
  std::unique_ptr<RawLogWriter> log_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<bool> failed_{false};
  mutable std::mutex error_mutex_;
  std::string error_;
};

}  // namespace armtrack::io
