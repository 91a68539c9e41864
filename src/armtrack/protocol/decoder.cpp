#include "armtrack/protocol/decoder.hpp"

#include <algorithm>
#include <cstring>

#include "armtrack/protocol/crc16.hpp"
#include "armtrack/protocol/encoder.hpp"

namespace armtrack::protocol {
namespace {

std::int16_t be16s(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[0] << 8) | p[1]));
}
std::uint16_t be16u(const std::uint8_t* p) {
  return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}

bool in_range(const RawFrame& f) {
  for (auto v : f.temp)
    if (v < -kMaxTempLsb - 1 || v > kMaxTempLsb) return false;
  for (auto v : f.accel)
    if (v < -kMaxInertialLsb - 1 || v > kMaxInertialLsb) return false;
  for (auto v : f.gyro)
    if (v < -kMaxInertialLsb - 1 || v > kMaxInertialLsb) return false;
  return f.sensor_id < kMaxSensors && f.cable_adc <= kMaxAdc &&
         (f.status & ~status::kValidMask) == 0;
}

void values_from_binary(const std::uint8_t* p, RawFrame& f) {
  for (int i = 0; i < 3; ++i) f.temp[i] = be16s(p + 2 * i);
  for (int i = 0; i < 3; ++i) f.accel[i] = be16s(p + 6 + 2 * i);
  for (int i = 0; i < 3; ++i) f.gyro[i] = be16s(p + 12 + 2 * i);
}

// Parses one ASCII decimal field ended by ','. Returns the position after the comma, nullptr
// if the field is malformed, or `end` if the buffer ends first.
const std::uint8_t* ascii_field(const std::uint8_t* p, const std::uint8_t* end, bool allow_sign,
                                long& value) {
  bool neg = false;
  if (p < end && *p == '-' && allow_sign) {
    neg = true;
    ++p;
  }
  long v = 0;
  int digits = 0;
  while (p < end && *p >= '0' && *p <= '9') {
    if (++digits > 5) return nullptr;
    v = v * 10 + (*p - '0');
    ++p;
  }
  if (p == end) return end;
  if (digits == 0 || *p != ',') return nullptr;
  value = neg ? -v : v;
  return p + 1;
}

}  // namespace

Decoder::Decoder(WireFormat format) : format_(format) {
  buf_.reserve(4096);
}

void Decoder::set_format(WireFormat format) {
  format_ = format;
  reset();
}

void Decoder::reset() {
  discard_buffered();
  reset_counters();
}

void Decoder::discard_buffered() {
  buf_.clear();
  skip_run_ = 0;
}

void Decoder::reset_counters() {
  seen_.fill(false);
  next_seq_ = 0;
}

std::size_t Decoder::finish(std::vector<RawFrame>& out) {
  const std::size_t before = out.size();
  process(true, out);
  skip(buf_.size());
  end_skip();
  buf_.clear();
  return out.size() - before;
}

void Decoder::skip(std::size_t n) {
  skip_run_ += n;
  stats_.bytes_skipped += n;
}

void Decoder::end_skip() {
  if (skip_run_ == 0) return;
  ++stats_.resyncs;
  if (format_.format == Format::kThesis) {
    // No counter: estimate the frames the damaged stretch held.
    const std::size_t size =
        last_frame_size_ ? last_frame_size_ : binary_frame_size(Format::kThesis);
    stats_.lost_frames += std::max<std::uint64_t>(1, (skip_run_ + size / 2) / size);
  }
  skip_run_ = 0;
}

long Decoder::try_frame(const std::uint8_t* p, std::size_t n, RawFrame& f) {
  const bool armtrack = format_.format == Format::kArmtrack;
  if (format_.encoding == Encoding::kBinary) {
    const std::size_t size = binary_frame_size(format_.format);
    if (n < size) return -1;
    if (p[size - 1] != kFooter) return 0;
    const std::uint8_t* q = p + 1;
    if (armtrack) {
      if (crc16_ccitt(p + 1, 25) != be16u(p + 26)) {
        ++stats_.crc_errors;
        return 0;
      }
      f.sensor_id = p[1];
      f.counter = be16u(p + 2);
      q = p + 4;
    }
    f.status = be16u(q);
    values_from_binary(q + 2, f);
    if (armtrack) f.cable_adc = be16u(q + 20);
    return in_range(f) ? static_cast<long>(size) : 0;
  }

  // ASCII: "A," fields "Z\r\n".
  const std::uint8_t* end = p + (n < kMaxAsciiFrameSize ? n : kMaxAsciiFrameSize);
  const bool truncated_view = n < kMaxAsciiFrameSize;
  const auto more = [&]() -> long { return truncated_view ? -1 : 0; };
  if (n < 2) return -1;
  if (p[1] != ',') return 0;
  const std::uint8_t* q = p + 2;
  long v[13] = {};
  const int nfields = armtrack ? 13 : 10;
  for (int i = 0; i < nfields; ++i) {
    const bool sign = armtrack ? (i >= 3 && i <= 11) : (i >= 1);
    q = ascii_field(q, end, sign, v[i]);
    if (q == nullptr) return 0;
    if (q == end) return more();
  }
  if (armtrack) {
    // CRC: 4 hex digits, then ','.
    if (end - q < 5) return more();
    std::uint16_t crc = 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint8_t c = q[i];
      int d;
      if (c >= '0' && c <= '9') {
        d = c - '0';
      } else if (c >= 'A' && c <= 'F') {
        d = c - 'A' + 10;
      } else {
        return 0;
      }
      crc = static_cast<std::uint16_t>((crc << 4) | d);
    }
    if (q[4] != ',') return 0;
    if (end - q < 8) return more();
    if (q[5] != kFooter || q[6] != '\r' || q[7] != '\n') return 0;
    if (crc16_ccitt(p + 2, static_cast<std::size_t>(q - (p + 2))) != crc) {
      ++stats_.crc_errors;
      return 0;
    }
    q += 8;
    if (v[0] > 255 || v[1] > 0xFFFF || v[2] > 0xFFFF || v[12] > 0xFFFF) return 0;
    f.sensor_id = static_cast<std::uint8_t>(v[0]);
    f.counter = static_cast<std::uint32_t>(v[1]);
    f.status = static_cast<std::uint16_t>(v[2]);
    for (int i = 0; i < 3; ++i) f.temp[i] = static_cast<std::int16_t>(v[3 + i]);
    for (int i = 0; i < 3; ++i) f.accel[i] = static_cast<std::int16_t>(v[6 + i]);
    for (int i = 0; i < 3; ++i) f.gyro[i] = static_cast<std::int16_t>(v[9 + i]);
    f.cable_adc = static_cast<std::uint16_t>(v[12]);
  } else {
    if (end - q < 3) return more();
    if (q[0] != kFooter || q[1] != '\r' || q[2] != '\n') return 0;
    q += 3;
    if (v[0] > 0xFFFF) return 0;
    f.status = static_cast<std::uint16_t>(v[0]);
    for (int i = 0; i < 3; ++i) f.temp[i] = static_cast<std::int16_t>(v[1 + i]);
    for (int i = 0; i < 3; ++i) f.accel[i] = static_cast<std::int16_t>(v[4 + i]);
    for (int i = 0; i < 3; ++i) f.gyro[i] = static_cast<std::int16_t>(v[7 + i]);
  }
  for (int i = 0; i < 3; ++i) {
    // Values wider than int16 were parsed as long: reject before they wrap.
    const long t = armtrack ? v[3 + i] : v[1 + i];
    const long a = armtrack ? v[6 + i] : v[4 + i];
    const long g = armtrack ? v[9 + i] : v[7 + i];
    if (t < -kMaxTempLsb - 1 || t > kMaxTempLsb || a < -kMaxInertialLsb - 1 ||
        a > kMaxInertialLsb || g < -kMaxInertialLsb - 1 || g > kMaxInertialLsb)
      return 0;
  }
  if (!in_range(f)) return 0;
  return static_cast<long>(q - p);
}

void Decoder::deliver(RawFrame& f, std::vector<RawFrame>& out) {
  if (format_.format == Format::kArmtrack) {
    const int id = f.sensor_id;
    const std::uint32_t wire = f.counter & 0xFFFF;
    if (!seen_[id]) {
      seen_[id] = true;
      last_counter_[id] = wire;
    } else {
      const std::uint32_t delta = (wire - last_counter_[id]) & 0xFFFF;
      if (delta == 0 || delta >= 0x8000) {
        // A repeat or a jump back: the device restarted its counter.
        ++stats_.counter_restarts;
        last_counter_[id] = wire;
      } else {
        stats_.lost_frames += delta - 1;
        last_counter_[id] += delta;
      }
    }
    f.counter = last_counter_[id];
  } else {
    f.counter = next_seq_++;
  }
  ++stats_.frames;
  out.push_back(f);
}

std::size_t Decoder::feed(std::span<const std::uint8_t> bytes, std::vector<RawFrame>& out) {
  stats_.bytes += bytes.size();
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  return process(false, out);
}

std::size_t Decoder::process(bool final, std::vector<RawFrame>& out) {
  const std::uint8_t* b = buf_.data();
  const std::size_t n = buf_.size();
  const std::size_t before = out.size();
  std::size_t p = 0;
  while (p < n) {
    if (b[p] != kHeader) {
      const void* next = std::memchr(b + p, kHeader, n - p);
      const std::size_t q =
          next ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(next) - b) : n;
      skip(q - p);
      p = q;
      continue;
    }
    RawFrame f;
    long r = try_frame(b + p, n - p, f);
    if (r > 0 && skip_run_ > 0 && format_.format == Format::kThesis) {
      // Without a CRC a frame found while out of sync could be a coincidence inside damaged
      // data: accept it only if the next frame's header follows (or the stream ended).
      const std::size_t after = p + static_cast<std::size_t>(r);
      if (after >= n) {
        if (!final) r = -1;
      } else if (b[after] != kHeader) {
        r = 0;
      }
    }
    if (r < 0) break;
    if (r == 0) {
      skip(1);
      ++p;
      continue;
    }
    end_skip();
    last_frame_size_ = static_cast<std::size_t>(r);
    deliver(f, out);
    p += static_cast<std::size_t>(r);
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(p));
  return out.size() - before;
}

}  // namespace armtrack::protocol
