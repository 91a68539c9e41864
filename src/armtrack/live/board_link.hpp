// Who opens and owns the sensor board's serial device for a live session: a real board on a
// port, or (wired in by app/) the emulated board on a pseudo-terminal. Either way the session's
// acquisition reads the bytes through the same serial code (io::Acquisition).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::live {

/// How the session configures the board (the acquisition sends the same over the link).
struct BoardLinkSettings {
  std::uint32_t sample_period_us = 0;
  protocol::WireFormat wire;
  int imu_count = 0;
};

class BoardLink {
 public:
  virtual ~BoardLink() = default;
  /// The hello message's `source`: the serial device, or "emulated:<scenario>".
  virtual std::string name() const = 0;
  /// Segment of each sensor, in sensor-id order.
  virtual std::vector<std::string> segments() const = 0;
  /// The arm when the session is given no arm.json; throws UsageError when the board knows none.
  virtual arm::ArmConfig default_arm_config() const = 0;
  /// Sample rate when the session sets none, Hz; 0 → arm.json's rate_hz.
  virtual double default_rate_hz() const { return 0.0; }
  /// The training plan (JSON) the board's patient performs, "" for none (a real patient): an
  /// emulated training session follows the plan and targets of the engine it was made with.
  virtual std::string training_plan_json() const { return {}; }
  /// The seed of the targets' placement the board's patient expects (0: none).
  virtual std::uint64_t training_seed() const { return 0; }
  /// Makes the device ready and returns the serial device the acquisition opens.
  virtual std::string open(const BoardLinkSettings& settings) = 0;
  /// Ends what open() started (after the acquisition stopped); no-op when not open.
  virtual void close() = 0;
};

/// A real board on a serial device (/dev/rfcomm0, /dev/ttyUSB0): nothing to start; its arm.json
/// must be given to the session.
class SerialBoardLink final : public BoardLink {
 public:
  SerialBoardLink(std::string port, std::vector<std::string> segments)
      : port_(std::move(port)), segments_(std::move(segments)) {}
  std::string name() const override { return port_; }
  std::vector<std::string> segments() const override { return segments_; }
  arm::ArmConfig default_arm_config() const override;
  std::string open(const BoardLinkSettings&) override { return port_; }
  void close() override {}

 private:
  std::string port_;
  std::vector<std::string> segments_;
};

}  // namespace armtrack::live
