#include "armtrack/io/raw_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <boost/crc.hpp>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "armtrack/core/error.hpp"

namespace armtrack::io {
namespace {

constexpr char kMagic[8] = {'A', 'T', 'L', 'O', 'G', '1', '\n', '\0'};
constexpr std::uint32_t kMaxRecord = 16u << 20;

void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put64(std::vector<std::uint8_t>& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get_le(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

RawLogWriter::RawLogWriter(const std::filesystem::path& path,
                           std::chrono::milliseconds sync_interval)
    : path_(path), sync_interval_(sync_interval), last_sync_(std::chrono::steady_clock::now()) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path.string() + ": cannot create: " + std::strerror(errno));
  buf_.assign(kMagic, kMagic + sizeof kMagic);
  record(LogRecordType::kConfig, {});  // (an empty config record marks a fresh log)
}

RawLogWriter::~RawLogWriter() {
  close();
}

void RawLogWriter::close() {
  if (fd_ < 0) return;
  ::fdatasync(fd_);
  ::close(fd_);
  fd_ = -1;
}

void RawLogWriter::sync() {
  if (fd_ >= 0) ::fdatasync(fd_);
  last_sync_ = std::chrono::steady_clock::now();
}

void RawLogWriter::record(LogRecordType type, std::span<const std::uint8_t> payload) {
  if (fd_ < 0) return;
  boost::crc_32_type crc;
  const auto t = static_cast<std::uint8_t>(type);
  crc.process_byte(t);
  crc.process_bytes(payload.data(), payload.size());
  put32(buf_, static_cast<std::uint32_t>(payload.size()));
  put32(buf_, crc.checksum());
  buf_.push_back(t);
  buf_.insert(buf_.end(), payload.begin(), payload.end());
  // One write(2) a record: what the port delivered is in the kernel before we read on.
  std::size_t done = 0;
  while (done < buf_.size()) {
    const ssize_t w = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      // Disk full, file too large, I/O error: cut the partial record so the log ends on a
      // whole one, and write nothing more.
      const int err = w < 0 ? errno : ENOSPC;
      if (::ftruncate(fd_, static_cast<off_t>(written_)) != 0) {
        // best effort: the reader stops at a truncated record anyway
      }
      buf_.clear();
      ::close(fd_);
      fd_ = -1;
      throw InputError(path_.string() + ": write failed: " + std::strerror(err) + " (" +
                       std::to_string(written_) + " bytes of whole records kept)");
    }
    done += static_cast<std::size_t>(w);
  }
  written_ += buf_.size();
  buf_.clear();
  if (std::chrono::steady_clock::now() - last_sync_ >= sync_interval_) sync();
}

void RawLogWriter::config(const std::string& json) {
  record(LogRecordType::kConfig,
         std::span(reinterpret_cast<const std::uint8_t*>(json.data()), json.size()));
}

void RawLogWriter::serial(std::span<const std::uint8_t> bytes, std::uint64_t host_ns) {
  std::vector<std::uint8_t> p;
  p.reserve(8 + bytes.size());
  put64(p, host_ns);
  p.insert(p.end(), bytes.begin(), bytes.end());
  record(LogRecordType::kSerial, p);
}

void RawLogWriter::stream_start(std::uint64_t host_ns) {
  std::vector<std::uint8_t> p;
  put64(p, host_ns);
  record(LogRecordType::kStreamStart, p);
}

LogReadResult read_raw_log(const std::filesystem::path& path,
                           const std::function<void(const LogRecord&)>& on_record) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
  const std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(in)),
                                       std::istreambuf_iterator<char>());
  LogReadResult r;
  r.file_bytes = data.size();
  if (data.size() < sizeof kMagic || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(path.string() + ": offset 0: not an armtrack raw log (bad magic)");
  std::size_t p = sizeof kMagic;
  const auto fail = [&](const std::string& what) {
    r.tail_error = path.string() + ": offset " + std::to_string(p) + ": " + what + "; read " +
                   std::to_string(r.records) + " good records (" + std::to_string(p) + " of " +
                   std::to_string(data.size()) + " bytes)";
  };
  while (p < data.size()) {
    if (data.size() - p < 9) {
      fail("truncated record header (the recording was cut off)");
      break;
    }
    const auto len = static_cast<std::uint32_t>(get_le(&data[p], 4));
    const auto crc = static_cast<std::uint32_t>(get_le(&data[p + 4], 4));
    if (len > kMaxRecord) {
      fail("bad record length " + std::to_string(len) + " (corrupt log)");
      break;
    }
    if (data.size() - p - 9 < len) {
      fail("truncated record (the recording was cut off)");
      break;
    }
    boost::crc_32_type c;
    c.process_bytes(&data[p + 8], 1 + len);
    if (c.checksum() != crc) {
      fail("CRC mismatch (corrupt record)");
      break;
    }
    const auto type = static_cast<LogRecordType>(data[p + 8]);
    const std::uint8_t* payload = &data[p + 9];
    LogRecord rec{type, 0, std::span(payload, len)};
    if (type == LogRecordType::kSerial || type == LogRecordType::kStreamStart) {
      if (len < 8) {
        fail("short record");
        break;
      }
      rec.host_ns = get_le(payload, 8);
      rec.payload = std::span(payload + 8, len - 8);
    } else if (type != LogRecordType::kConfig) {
      fail("unknown record type " + std::to_string(data[p + 8]));
      break;
    }
    on_record(rec);
    ++r.records;
    p += 9 + len;
  }
  r.valid_bytes = p;
  return r;
}

}  // namespace armtrack::io
