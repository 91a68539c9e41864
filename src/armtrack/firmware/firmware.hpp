// The sensor board's firmware: sampler, packetiser and serial menu over the HAL; no heap, no
// exceptions, no threads. See docs/protocol.md, 'The serial menu'.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "armtrack/firmware/adis16350_driver.hpp"
#include "armtrack/firmware/hal.hpp"
#include "armtrack/protocol/device_codec.hpp"
#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::firmware {

inline constexpr const char* kFirmwareVersion = "1.0";
inline constexpr std::uint32_t kMinPeriodUs = 1221;     ///< 819.2 Hz, the ADIS16350's fastest
inline constexpr std::uint32_t kMaxPeriodUs = 1000000;  ///< 1 Hz
inline constexpr std::uint8_t kCableAdcChannel = 0;     ///< AN0 (§3.2.1)

/// The board's configuration (power-up defaults = the thesis device).
struct FirmwareSettings {
  std::uint32_t sample_period_us = protocol::kDefaultSamplePeriodUs;
  protocol::GyroRange gyro_range = protocol::GyroRange::kDps300;
  std::uint8_t filter_log2_taps = 1;  ///< two-tap filter, as in the thesis' noise figure
  protocol::WireFormat wire{protocol::Format::kArmtrack, protocol::Encoding::kAscii};
  std::uint8_t imu_count = 1;  ///< IMUs on chip selects 0..imu_count-1
  bool streaming = false;      ///< stream from power-up (offline simulation)
};

/// Sees every frame the packetiser sends (the emulator's ground truth); optional.
class FrameObserver {
 public:
  virtual void on_frame(const protocol::RawFrame& frame, protocol::WireFormat wire) = 0;
  /// A frame sampled but not sent: the UART's buffer had no room (the next one is flagged
  /// overrun). The sample is lost on the board, before the link.
  virtual void on_dropped(const protocol::RawFrame& /*frame*/) {}

 protected:
  ~FrameObserver() = default;
};

class Firmware {
 public:
  Firmware(const Hal& hal, const FirmwareSettings& settings = {});

  /// Power-up: configures the IMUs and prints the banner.
  void init();
  /// One pass of the main loop: handles received bytes, samples and sends if a sample is due.
  void poll();
  /// Tick time of the next sample (or a time soon, for input polling, when not streaming).
  std::uint64_t next_wakeup_us() const;

  const FirmwareSettings& settings() const { return settings_; }
  /// Sample counter: samples since power-up or the last rate change (sample k was taken at
  /// tick base + k·period).
  std::uint32_t counter() const { return counter_; }
  std::uint32_t frames_dropped() const { return frames_dropped_; }
  void set_observer(FrameObserver* observer) { observer_ = observer; }

 private:
  void sample_and_send();
  void handle_byte(std::uint8_t c);
  void handle_line();
  void configure_imus();
  void restart_sampler();
  void send(const char* text);
  void send_line(const char* text);
  void send_menu();
  void send_status();
  void reply_ok(const char* what);

  Hal hal_;
  FirmwareSettings settings_;
  FrameObserver* observer_ = nullptr;
  std::array<Adis16350Driver, protocol::kMaxSensors> imus_;
  std::uint64_t base_us_ = 0;
  std::uint32_t counter_ = 0;
  std::uint32_t frames_dropped_ = 0;
  bool overrun_pending_ = false;
  std::array<char, 48> line_{};
  std::size_t line_n_ = 0;
  bool line_overflow_ = false;
  bool last_was_cr_ = false;
};

}  // namespace armtrack::firmware
