#include "armtrack/io/recording_tap.hpp"

#include "armtrack/io/acquisition.hpp"
#include "armtrack/io/raw_log.hpp"

namespace armtrack::io {

RecordingTap::RecordingTap(const std::filesystem::path& log, SessionConfig config)
    : log_path_(log), config_(std::move(config)), log_(std::make_unique<RawLogWriter>(log)) {}

RecordingTap::RecordingTap(const SessionPaths& paths, SessionConfig config,
                           std::uint64_t max_rows)
    : log_path_(paths.log),
      config_(std::move(config)),
      session_(std::make_unique<SessionDecoder>(paths, max_rows)),
      log_(std::make_unique<RawLogWriter>(paths.log)) {}

RecordingTap::~RecordingTap() = default;

void RecordingTap::attach(Acquisition& acq) {
  acquisition_ = &acq;
  t0_ = std::chrono::steady_clock::now();
  acq.on_raw([this](std::span<const std::uint8_t> bytes, std::chrono::steady_clock::time_point when,
                    bool stream_start) { record(bytes, when, stream_start); });
}

void RecordingTap::record(std::span<const std::uint8_t> bytes,
                          std::chrono::steady_clock::time_point when, bool stream_start) {
  if (failed_) return;
  const auto ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(when - t0_).count());
  try {
    if (stream_start) {
      // The configuration the board confirmed, then the marker (the decoder resynchronises
      // there).
      config_.device = acquisition_->stats().device;
      log_->config(config_.to_json());
      log_->stream_start(ns);
      if (session_) {
        session_->config(config_);
        session_->stream_start();
      }
      return;
    }
    if (full()) return;
    log_->serial(bytes, ns);
    if (session_) session_->bytes(bytes);
  } catch (const std::exception& e) {
    // Not a link problem: the acquisition must not reconnect for it, tracking goes on.
    {
      std::lock_guard lock(error_mutex_);
      error_ = e.what();
    }
    failed_ = true;
  }
}

std::string RecordingTap::error() const {
  std::lock_guard lock(error_mutex_);
  return error_;
}

std::uint64_t RecordingTap::rows() const {
  return session_ ? session_->rows() : 0;
}

bool RecordingTap::full() const {
  return session_ && session_->full();
}

void RecordingTap::close() {
  if (log_) log_->close();
}

void RecordingTap::commit() {
  if (session_) session_->commit();
}

void RecordingTap::discard() {
  log_.reset();
  std::filesystem::remove(log_path_);
}

}  // namespace armtrack::io
