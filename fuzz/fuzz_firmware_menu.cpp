// Fuzz target: the firmware's serial menu (docs/protocol.md, 'Serial menu') on the emulated
// board — the register-level models and the real firmware core. The input is what arrives at
// the board's UART, in chunks separated by the virtual time it runs between them (byte 0 of each
// chunk: its length; byte 1: milliseconds to run after it). The firmware must never crash, hang
// or overrun a buffer, whatever arrives.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "armtrack/firmware/firmware.hpp"
#include "armtrack/sim/board_source.hpp"
#include "armtrack/sim/virtual_device.hpp"

using namespace armtrack;

namespace {

/// A board at rest on a table, two IMUs and the cable at mid-stroke.
class RestingBoard final : public sim::BoardSource {
 public:
  int imu_count() const override { return 2; }
  sim::BoardReading sample(double) override {
    sim::BoardReading r;
    for (auto& imu : r.imu) imu.acc = Vec3(0.0, 0.0, 9.81);
    r.cable_mm = 20.0;
    return r;
  }
  double duration() const override { return 1e9; }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RestingBoard source;
  firmware::FirmwareSettings settings;
  settings.imu_count = 2;
  sim::VirtualBoard board(source, settings);
  std::vector<std::uint8_t> out;
  std::size_t at = 0;
  while (at + 2 <= size) {
    const std::size_t n = std::min<std::size_t>(data[at], size - at - 2);
    const std::uint64_t run_us = 1000ull * data[at + 1];
    at += 2;
    board.receive(std::span<const std::uint8_t>(data + at, n));
    at += n;
    board.advance_to(board.now_us() + run_us);
    board.take_output(out);
    out.clear();
  }
  return 0;
}
