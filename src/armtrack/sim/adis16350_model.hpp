// Register-level model of the ADIS16350 as seen over SPI: the device's output stage on top of a
// BoardSource. See docs/simulation.md, 'Device models'.
#pragma once

#include <array>
#include <cstdint>

#include "armtrack/protocol/device_codec.hpp"
#include "armtrack/sim/board_source.hpp"

namespace armtrack::sim {

class Adis16350Model {
 public:
  Adis16350Model() = default;

  /// One 16-bit SPI frame at time `t` (s), when the sense elements read `now`; returns the
  /// response to the previous frame's read command (the device's one-frame pipeline). A reading
  /// at a new `t` sets the ND flag of every output.
  std::uint16_t transfer(std::uint16_t mosi, const ImuReading& now, double t);

  protocol::GyroRange gyro_range() const;
  std::uint8_t filter_log2_taps() const { return static_cast<std::uint8_t>(sens_avg_ & 0x7); }
  std::uint16_t smpl_prd() const { return smpl_prd_; }
  /// Sets STATUS bits (e.g. a supply alarm) and raises EA on the outputs until STATUS is read.
  void raise_status(std::uint16_t bits) { status_ |= bits; }

  /// The register value an output would read for `r` (no flags), for tests.
  std::uint16_t output_register(std::uint8_t addr, const ImuReading& r) const;

 private:
  std::uint16_t read_register(std::uint8_t addr, const ImuReading& now);
  void latch(double t);
  void write_byte(std::uint8_t addr, std::uint8_t value);

  std::uint16_t pending_read_ = 0xFFFF;  // address requested by the previous frame
  std::uint16_t smpl_prd_ = 0x0001;
  std::uint16_t sens_avg_ = 0x0402;  // datasheet default: ±300 °/s, 4 taps
  std::uint16_t status_ = 0;
  std::uint16_t glob_cmd_ = 0;
  // ND per output register: cleared on read, set when a new reading is seen.
  std::array<bool, 12> new_data_{};
  double last_t_ = -1e300;
};

}  // namespace armtrack::sim
