// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection), the armtrack frame's check;
// table-driven, shared with the firmware. See docs/protocol.md, 'armtrack format'.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace armtrack::protocol {

namespace detail {
constexpr std::array<std::uint16_t, 256> make_crc16_table() {
  std::array<std::uint16_t, 256> t{};
  for (int i = 0; i < 256; ++i) {
    auto c = static_cast<std::uint16_t>(i << 8);
    for (int b = 0; b < 8; ++b)
      c = static_cast<std::uint16_t>((c & 0x8000) ? (c << 1) ^ 0x1021 : (c << 1));
    t[static_cast<std::size_t>(i)] = c;
  }
  return t;
}
inline constexpr std::array<std::uint16_t, 256> kCrc16Table = make_crc16_table();
}  // namespace detail

constexpr std::uint16_t crc16_ccitt(const std::uint8_t* data, std::size_t n,
                                    std::uint16_t crc = 0xFFFF) {
  for (std::size_t i = 0; i < n; ++i)
    crc =
        static_cast<std::uint16_t>((crc << 8) ^ detail::kCrc16Table[((crc >> 8) ^ data[i]) & 0xFF]);
  return crc;
}

}  // namespace armtrack::protocol
