// The crash-safe raw log (.atlog): every byte the port delivered, in append-only checksummed
// records. See docs/acquisition.md, 'Raw log format'.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace armtrack::io {

enum class LogRecordType : std::uint8_t { kConfig = 1, kSerial = 2, kStreamStart = 3 };

class RawLogWriter {
 public:
  /// Creates (truncates) the file; throws InputError naming it on failure.
  explicit RawLogWriter(const std::filesystem::path& path,
                        std::chrono::milliseconds sync_interval = std::chrono::milliseconds(1000));
  ~RawLogWriter();  ///< sync + close
  RawLogWriter(const RawLogWriter&) = delete;
  RawLogWriter& operator=(const RawLogWriter&) = delete;

  /// The writers below throw InputError naming the file when a write fails (disk full, file
  /// size limit): the log is cut back to its last whole record and closed; later calls do
  /// nothing.
  void config(const std::string& json);
  void serial(std::span<const std::uint8_t> bytes, std::uint64_t host_ns);
  void stream_start(std::uint64_t host_ns);
  /// fdatasync now.
  void sync();
  void close();
  const std::filesystem::path& path() const { return path_; }

 private:
  void record(LogRecordType type, std::span<const std::uint8_t> payload);

  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t written_ = 0;  ///< bytes of whole records in the file
  std::vector<std::uint8_t> buf_;
  std::chrono::milliseconds sync_interval_;
  std::chrono::steady_clock::time_point last_sync_;
};

struct LogRecord {
  LogRecordType type;
  std::uint64_t host_ns = 0;              ///< kSerial / kStreamStart
  std::span<const std::uint8_t> payload;  ///< bytes (kSerial) or JSON (kConfig)
};

struct LogReadResult {
  std::uint64_t records = 0;      ///< good records read
  std::uint64_t valid_bytes = 0;  ///< file offset where the good part ends
  std::uint64_t file_bytes = 0;
  /// "" if the whole file read; else one line: "PATH: offset N: truncated record" (a cut-off
  /// tail) / "CRC mismatch" / "bad record length", with what was recovered.
  std::string tail_error;
  /// Damage inside the log, skipped by resynchronising on the next valid record (magic-free:
  /// plausible header + CRC): how many damaged stretches, their bytes, and the first one as one
  /// line "PATH: offset N: what; skipped B bytes to the next valid record at offset M".
  std::uint64_t damaged_regions = 0;
  std::uint64_t skipped_bytes = 0;
  std::string damage;
};

/// Reads every good record in order. A damaged record with a valid one after it is skipped
/// (resynchronising on the next record whose header and CRC are valid); damage with nothing valid
/// after it ends the read (the tail). Throws InputError if the file cannot be opened or lacks
/// the magic.
LogReadResult read_raw_log(const std::filesystem::path& path,
                           const std::function<void(const LogRecord&)>& on_record);

}  // namespace armtrack::io
