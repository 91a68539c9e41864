// The emulated sensor board: the real firmware on register-level device models fed by a
// BoardSource, offline or in real time on a pty; time s. See docs/acquisition.md, 'APIs for other
// modules'.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "armtrack/core/sample.hpp"
#include "armtrack/firmware/firmware.hpp"
#include "armtrack/sim/adis16350_model.hpp"
#include "armtrack/sim/board_source.hpp"
#include "armtrack/sim/cable_adc_model.hpp"
#include "armtrack/sim/link_faults.hpp"
#include "armtrack/sim/rn41_model.hpp"

namespace armtrack::sim {

/// The board without any transport: firmware + models on a virtual clock.
class VirtualBoard {
 public:
  VirtualBoard(BoardSource& source, const firmware::FirmwareSettings& settings);
  ~VirtualBoard();
  VirtualBoard(const VirtualBoard&) = delete;
  VirtualBoard& operator=(const VirtualBoard&) = delete;

  /// Runs the firmware up to virtual time `t_us` (every sample due on the way is taken at its
  /// own time).
  void advance_to(std::uint64_t t_us);
  /// Bytes arriving at the board's UART.
  void receive(std::span<const std::uint8_t> bytes);
  /// Moves what the board's UART sent since the last call to the end of `out`.
  void take_output(std::vector<std::uint8_t>& out);
  std::uint64_t now_us() const;
  std::uint64_t next_wakeup_us() const;

  const firmware::Firmware& firmware() const;
  /// Sees every frame the firmware sends (the emulator's ground truth). Not owned.
  void set_observer(firmware::FrameObserver* observer);
  Adis16350Model& imu(int i);
  /// UART transmit buffer size, bytes (frames that don't fit are dropped and flagged).
  void set_uart_buffer(std::size_t bytes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs the board for `seconds` of device time over `source` and returns its UART byte stream.
/// `settings.streaming` should be true (otherwise only the power-up banner comes out).
std::vector<std::uint8_t> run_offline(BoardSource& source,
                                      const firmware::FirmwareSettings& settings, double seconds);
/// run_offline() decoded by protocol::Decoder and the device codec: SI samples, t = counter ·
/// period (all sensors interleaved in send order; host_time left default).
std::vector<ImuSample> simulate_samples(BoardSource& source,
                                        const firmware::FirmwareSettings& settings, double seconds);

struct VirtualDeviceSettings {
  firmware::FirmwareSettings firmware;  ///< power-up configuration of the board
  bool rn41 = true;                     ///< put the emulated RN-41 between pty and board
  bool rn41_connected = true;           ///< link up at start (else the PC must "C")
  /// The device's baud rate. If the pty's line speed (set by the PC side) differs, bytes are
  /// garbled both ways, as on a real serial line. 0 = accept any speed.
  unsigned baud = 115200;
  /// Fault injection for tests: drop the radio link after this many seconds (PC must
  /// reconnect) / stop responding altogether (firmware hangs).
  double drop_link_after_s = std::numeric_limits<double>::infinity();
  double stall_after_s = std::numeric_limits<double>::infinity();
  /// Recurring faults on the bytes to the PC (see link_faults.hpp); none by default.
  LinkFaultSettings link_faults;
};

struct VirtualDeviceStats {
  std::uint64_t bytes_to_pc = 0;
  std::uint64_t bytes_from_pc = 0;
  std::uint64_t bytes_dropped = 0;  ///< pty full (no reader) or link down
  std::uint32_t frames_sent = 0;
  bool link_up = false;
  bool baud_mismatch = false;
  LinkFaultStats link_faults;
};

/// The board on a pseudo-terminal, in real time, in its own thread.
class VirtualDevice {
 public:
  /// `source` must outlive the device and is only used from the device's thread.
  VirtualDevice(BoardSource& source, VirtualDeviceSettings settings = {});
  ~VirtualDevice();  ///< stop()
  VirtualDevice(const VirtualDevice&) = delete;
  VirtualDevice& operator=(const VirtualDevice&) = delete;

  /// Creates the pty (posix_openpt; raw, 115200 baud) and starts the thread. Throws
  /// InputError if no pty can be created.
  void start();
  void stop();
  /// Path of the pty's slave side, e.g. "/dev/pts/7" (valid after start()).
  const std::string& slave_path() const { return slave_path_; }
  /// Called on the device's thread for every frame sent (ground truth), with the board
  /// settings in force. Set before start().
  using FrameCallback =
      std::function<void(const protocol::RawFrame&, const firmware::FirmwareSettings&)>;
  void on_frame(FrameCallback cb) { on_frame_ = std::move(cb); }
  /// Called on the device's thread for every frame the board sampled but could not send (its
  /// UART buffer was full, e.g. while the radio link was down). Set before start().
  void on_dropped(FrameCallback cb) { on_dropped_ = std::move(cb); }
  VirtualDeviceStats stats() const;
  /// The fault injector, for its frame sets; read it only after stop().
  const LinkFaultInjector& link_faults() const { return *injector_; }

 private:
  void run();

  BoardSource& source_;
  VirtualDeviceSettings settings_;
  FrameCallback on_frame_;
  FrameCallback on_dropped_;
  std::unique_ptr<LinkFaultInjector> injector_;
  std::string slave_path_;
  int master_fd_ = -1;
  int slave_keep_fd_ = -1;
  int wake_pipe_[2] = {-1, -1};
  std::thread thread_;
  std::atomic<bool> running_{false};
  mutable std::mutex stats_mutex_;
  VirtualDeviceStats stats_;
};

}  // namespace armtrack::sim
