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

namespace {

// What sits at offset p of a log: a whole valid record, a record running past the end of the
// file (a cut-off tail — or a damaged length), or damage.
enum class At { kRecord, kTruncated, kDamaged };
struct Parsed {
  At at = At::kDamaged;
  LogRecord rec{LogRecordType::kConfig, 0, {}};
  std::size_t size = 0;  // header + payload
  std::string what;
};

Parsed parse_record(const std::vector<std::uint8_t>& data, std::size_t p) {
  Parsed r;
  if (data.size() - p < 9) {
    r.at = At::kTruncated;
    r.what = "truncated record header (the recording was cut off)";
    return r;
  }
  const auto len = static_cast<std::uint32_t>(get_le(&data[p], 4));
  const auto crc = static_cast<std::uint32_t>(get_le(&data[p + 4], 4));
  if (len > kMaxRecord) {
    r.what = "bad record length " + std::to_string(len) + " (corrupt log)";
    return r;
  }
  if (data.size() - p - 9 < len) {
    r.at = At::kTruncated;
    r.what = "truncated record (the recording was cut off)";
    return r;
  }
  boost::crc_32_type c;
  c.process_bytes(&data[p + 8], 1 + len);
  if (c.checksum() != crc) {
    r.what = "CRC mismatch (corrupt record)";
    return r;
  }
  const std::uint8_t t = data[p + 8];
  if (t < 1 || t > 3) {
    r.what = "unknown record type " + std::to_string(t);
    return r;
  }
  const auto type = static_cast<LogRecordType>(t);
  const std::uint8_t* payload = &data[p + 9];
  r.rec = LogRecord{type, 0, std::span(payload, len)};
  if (type == LogRecordType::kSerial || type == LogRecordType::kStreamStart) {
    if (len < 8) {
      r.what = "short record";
      return r;
    }
    r.rec.host_ns = get_le(payload, 8);
    r.rec.payload = std::span(payload + 8, len - 8);
  }
  r.at = At::kRecord;
  r.size = 9 + len;
  return r;
}

// The next offset after `from` where a valid record starts (plausible type byte first, then the
// length and the CRC), or data.size(). `budget` caps the bytes checksummed over the whole read, so
// a crafted file cannot make the scan quadratic.
std::size_t resynchronise(const std::vector<std::uint8_t>& data, std::size_t from,
                          std::uint64_t& budget) {
  for (std::size_t q = from; q + 9 <= data.size(); ++q) {
    const std::uint8_t t = data[q + 8];
    if (t < 1 || t > 3) continue;
    const auto len = static_cast<std::uint32_t>(get_le(&data[q], 4));
    if (len > kMaxRecord || data.size() - q - 9 < len) continue;
    if (budget < len) return data.size();
    budget -= len;
    if (parse_record(data, q).at == At::kRecord) return q;
  }
  return data.size();
}

}  // namespace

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
  std::uint64_t budget = 32 * static_cast<std::uint64_t>(data.size()) + (1u << 20);
  std::size_t p = sizeof kMagic;
  while (p < data.size()) {
    const Parsed rec = parse_record(data, p);
    if (rec.at == At::kRecord) {
      on_record(rec.rec);
      ++r.records;
      p += rec.size;
      continue;
    }
    // Damage, or what looks like a cut-off tail: a valid record further on means the bytes in
    // between are damaged (a flipped length bit reads as a cut-off); skip them and go on.
    const std::size_t q = resynchronise(data, p + 1, budget);
    if (q < data.size()) {
      r.skipped_bytes += q - p;
      ++r.damaged_regions;
      if (r.damage.empty())
        r.damage = path.string() + ": offset " + std::to_string(p) + ": " + rec.what +
                   "; skipped " + std::to_string(q - p) + " bytes to the next valid record at " +
                   "offset " + std::to_string(q);
      p = q;
      continue;
    }
    r.tail_error = path.string() + ": offset " + std::to_string(p) + ": " + rec.what + "; read " +
                   std::to_string(r.records) + " good records (" + std::to_string(p) + " of " +
                   std::to_string(data.size()) + " bytes)";
    break;
  }
  r.valid_bytes = p;
  return r;
}

}  // namespace armtrack::io
