// Writing a session (IMU CSV in SI units, the thesis' text format) from live samples or a raw log,
// one code path. See docs/acquisition.md, '`armtrack record`'.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "armtrack/core/sample.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/raw_log.hpp"
#include "armtrack/protocol/counter_grouper.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/device_codec.hpp"
#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::io {

struct SessionPaths {
  std::filesystem::path csv, txt, log;
};
/// session → session.csv/.txt/.atlog (a known extension on `output` is stripped first).
SessionPaths session_paths(const std::filesystem::path& output);

/// Longest sample period a session accepts, µs (the board's slowest rate is 1 Hz).
inline constexpr std::int64_t kMaxSamplePeriodUs = 1'000'000;
/// A segment name (CSV column prefix): letters, digits, '_' and '-', at most 32; "" for a single
/// IMU. Anything else (a comma, a newline) would break the CSV header.
bool valid_segment_name(const std::string& name);

/// What a session's files need to know about the device.
struct SessionConfig {
  protocol::WireFormat wire;
  protocol::DeviceConfig device;
  int imu_count = 1;
  std::vector<std::string> segments;  ///< CSV prefix per sensor id ("" for a single IMU)
  std::string port;
  std::uint64_t max_rows = 0;  ///< the recording's sample limit (0 = none), applied by convert too
  std::string to_json() const;
  /// Throws InputError "SOURCE: bad config record: …".
  static SessionConfig from_json(const std::string& json, const std::string& source);
};

/// Writes session.csv and session.txt as samples arrive; commit() renames them into place.
/// Rows: one per sample counter; with several IMUs a row is written when every sensor's sample
/// of that counter has arrived (or a later counter shows it was lost: its cells are empty/NaN).
class SessionWriter {
 public:
  SessionWriter(const SessionPaths& paths, const SessionConfig& config);
  ~SessionWriter();
  void add(const ImuSample& sample, const protocol::RawFrame& raw);
  std::uint64_t rows() const { return rows_; }
  void commit();

 private:
  void write_row(const protocol::CounterGroup& group);

  SessionConfig config_;
  std::unique_ptr<CsvWriter> csv_;
  std::unique_ptr<AtomicFile> txt_;
  protocol::CounterGrouper grouper_;
  std::vector<double> row_;
  std::uint64_t rows_ = 0;
};

/// Raw serial bytes → session files: the one path from the port's bytes to session.csv/.txt,
/// used live by `armtrack record` and offline by `armtrack convert` (so both give identical
/// files). Feed config(), stream_start() and bytes() in the order they happened.
class SessionDecoder {
 public:
  explicit SessionDecoder(SessionPaths paths, std::uint64_t max_rows = UINT64_MAX);
  ~SessionDecoder();
  /// The first config creates the files; later ones must have the same wire format and IMU
  /// count (they may confirm a different sample period: it applies from then on).
  void config(const SessionConfig& config);
  /// The board was told to start: the decoder resynchronises and forgets counter history.
  void stream_start();
  void bytes(std::span<const std::uint8_t> bytes);
  /// Rows (sample counters) written so far; frames past max_rows are ignored.
  std::uint64_t rows() const { return rows_.load(); }
  bool full() const { return rows_.load() >= max_rows_; }
  const protocol::DecoderStats& stats() const { return decoder_.stats(); }
  bool has_config() const { return writer_ != nullptr; }
  /// Finishes and renames the files into place.
  void commit();

 private:
  SessionPaths paths_;
  std::uint64_t max_rows_;
  std::optional<SessionConfig> config_;
  std::unique_ptr<SessionWriter> writer_;
  protocol::Decoder decoder_;
  std::vector<protocol::RawFrame> frames_;
  std::atomic<std::uint64_t> rows_{0};
  std::optional<std::uint32_t> last_counter_;
};

/// Feeds every good record of a raw log to `session`, in order (what `armtrack convert` does);
/// a damaged tail is reported in the result. Throws InputError for a bad config record.
LogReadResult decode_raw_log(const std::filesystem::path& log, SessionDecoder& session);

}  // namespace armtrack::io
