// Recording a session from the sensor board (`armtrack record`): acquisition plus recording tap.
// See docs/acquisition.md, 'APIs for other modules'.
#pragma once

#include <cstdint>
#include <memory>

#include "armtrack/io/acquisition.hpp"
#include "armtrack/io/recording.hpp"
#include "armtrack/io/recording_tap.hpp"

namespace armtrack::io {

class SessionRecorder {
 public:
  /// `config`: the session's wire format, IMUs, segments, port and max_rows (its device
  /// settings come from the board). Records at most `max_rows` rows (UINT64_MAX: until
  /// stopped). Creates the raw log (throws InputError naming it).
  SessionRecorder(const AcquisitionSettings& settings, const SessionPaths& paths,
                  const SessionConfig& config, std::uint64_t max_rows);
  ~SessionRecorder();

  /// Link events (state changes with their one-line message), on the acquisition thread.
  void on_event(Acquisition::EventCallback cb) { acquisition_.on_event(std::move(cb)); }
  /// Opens the port and starts acquiring; if the port cannot be opened the raw log is removed
  /// and the InputError rethrown.
  void start();
  /// The row limit is reached, the link failed for good or a write failed (disk full).
  bool done() const;
  /// Stops the acquisition and closes the raw log.
  void stop();
  /// After stop(): renames session.csv/.txt into place, or, if a write failed or the link
  /// failed before the row limit, throws InputError with the reason and where the samples so
  /// far are kept.
  void finish();

  std::uint64_t rows() const { return tap_.rows(); }
  AcquisitionStats stats() const { return acquisition_.stats(); }
  const SessionPaths& paths() const { return paths_; }

 private:
  SessionPaths paths_;
  Acquisition acquisition_;
  RecordingTap tap_;
};

}  // namespace armtrack::io
