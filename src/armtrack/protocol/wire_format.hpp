// The board's wire formats (thesis and armtrack layouts, binary and ASCII); header only, heap-free
// and exception-free (the firmware uses it). See docs/protocol.md for the byte-by-byte layout.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace armtrack::protocol {

enum class Format : std::uint8_t { kThesis, kArmtrack };
enum class Encoding : std::uint8_t { kAscii, kBinary };

struct WireFormat {
  Format format = Format::kArmtrack;
  Encoding encoding = Encoding::kBinary;
  friend bool operator==(const WireFormat&, const WireFormat&) = default;
};

inline constexpr std::uint8_t kHeader = 'A';
inline constexpr std::uint8_t kFooter = 'Z';
inline constexpr std::size_t kThesisBinarySize = 22;
inline constexpr std::size_t kArmtrackBinarySize = 29;
/// Longest ASCII frame, "\r\n" included (armtrack with every field at its widest is 88 bytes).
inline constexpr std::size_t kMaxAsciiFrameSize = 96;
/// Largest frame of any format: the size of an encoder output buffer that always suffices.
inline constexpr std::size_t kMaxFrameSize = kMaxAsciiFrameSize;
inline constexpr int kMaxSensors = 4;

/// Ranges of the device's fields, for plausibility checks in the decoder (ADIS16350 outputs are
/// 14-bit two's complement, temperatures 12-bit, the cable ADC 12-bit unsigned).
inline constexpr int kMaxInertialLsb = 8191;
inline constexpr int kMaxTempLsb = 2047;
inline constexpr int kMaxAdc = 4095;

/// Status bits. The low byte is the ADIS16350 STATUS register of sensor `sensor_id`; the
/// firmware adds the high bits.
namespace status {
inline constexpr std::uint16_t kAdisMask = 0x00FF;
/// An output register had its alarm (EA) flag set.
inline constexpr std::uint16_t kAlarm = 1u << 14;
/// An output register had no new data (ND clear): the sample repeats the previous one.
inline constexpr std::uint16_t kStale = 1u << 15;
/// The UART transmit buffer was full at least once since the last frame: frames were dropped.
inline constexpr std::uint16_t kOverrun = 1u << 13;
/// Bits 8..12 are reserved and always 0 (the decoder rejects frames that set them).
inline constexpr std::uint16_t kValidMask = 0xE0FF;
}  // namespace status

/// One frame as the device sends it: raw device values (LSB, the device's sign convention).
struct RawFrame {
  /// Sample counter. On the wire 16 bits (armtrack format only); the decoder unwraps it to 32
  /// bits per sensor, and numbers thesis-format frames 0, 1, 2… in arrival order.
  std::uint32_t counter = 0;
  std::uint8_t sensor_id = 0;           ///< 0..3 (armtrack format only)
  std::uint16_t status = 0;             ///< see namespace status
  std::array<std::int16_t, 3> temp{};   ///< TempX/Y/Z, 12-bit, 0 = 25 °C
  std::array<std::int16_t, 3> accel{};  ///< AccelX/Y/Z, 14-bit, −1 g on an up axis
  std::array<std::int16_t, 3> gyro{};   ///< Pitch/Roll/Yaw = rates about x/y/z, 14-bit
  std::uint16_t cable_adc = 0;          ///< hook-cable sensor, 12-bit (armtrack format only)
  friend bool operator==(const RawFrame&, const RawFrame&) = default;
};

constexpr std::string_view to_string(Format f) {
  return f == Format::kThesis ? "thesis" : "armtrack";
}
constexpr std::string_view to_string(Encoding e) {
  return e == Encoding::kAscii ? "ascii" : "binary";
}
/// Parses "thesis"/"armtrack"; returns false on anything else.
constexpr bool parse_format(std::string_view s, Format& out) {
  if (s == "thesis") return out = Format::kThesis, true;
  if (s == "armtrack") return out = Format::kArmtrack, true;
  return false;
}
/// Parses "ascii"/"binary"; returns false on anything else.
constexpr bool parse_encoding(std::string_view s, Encoding& out) {
  if (s == "ascii") return out = Encoding::kAscii, true;
  if (s == "binary") return out = Encoding::kBinary, true;
  return false;
}

}  // namespace armtrack::protocol
