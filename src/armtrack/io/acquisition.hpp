// Serial acquisition, the PC side of the board's link (thesis §3.4.2): one code path for rfcomm,
// USB serial and the emulator's pty; samples in SI. See docs/acquisition.md, 'Link negotiation'.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>

#include "armtrack/core/sample.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/device_codec.hpp"
#include "armtrack/protocol/wire_format.hpp"

namespace armtrack::io {

struct AcquisitionSettings {
  std::string port;        ///< device path
  unsigned baud = 115200;  ///< the RN-41's default rate
  protocol::WireFormat wire{protocol::Format::kArmtrack, protocol::Encoding::kBinary};
  /// Sample period to configure, µs (default 10 380 µs = 96.34 Hz, the thesis device).
  std::uint32_t sample_period_us = protocol::kDefaultSamplePeriodUs;
  protocol::GyroRange gyro_range = protocol::GyroRange::kDps300;
  int filter_log2_taps = 1;  ///< ADIS16350 filter: 2^n taps (thesis: two-tap)
  int imu_count = 1;         ///< IMUs the board should read (1..4)
  std::string rn41_address;  ///< remote for "C,<address>"; "" = the module's stored one
  bool configure = true;     ///< false: only "start" (keep the board's own settings)
  std::chrono::milliseconds response_timeout{700};  ///< per command answer
  std::chrono::milliseconds data_timeout{2000};     ///< no good frame for this long = link lost
  int max_reconnects = 3;                           ///< in a row; -1 = forever
  std::chrono::milliseconds reconnect_delay{500};
};

enum class LinkState {
  kIdle,
  kOpening,
  kNegotiating,
  kStreaming,
  kReconnecting,
  kStopped,
  kFailed
};
const char* to_string(LinkState s);

struct AcquisitionStats {
  LinkState state = LinkState::kIdle;
  bool rn41 = false;              ///< an RN-41 answered "$$$"
  std::uint64_t samples = 0;      ///< delivered
  std::uint64_t bytes = 0;        ///< received
  std::uint64_t lost_frames = 0;  ///< counted by the decoder (all connects)
  std::uint64_t crc_errors = 0;
  std::uint64_t resyncs = 0;
  std::uint64_t bytes_skipped = 0;
  std::uint32_t reconnects = 0;   ///< successful re-negotiations
  double samples_per_s = 0.0;     ///< over the last ~second
  protocol::DeviceConfig device;  ///< as confirmed by the board
  std::string last_event;         ///< latest notable event, one line (for progress)
};

class Acquisition {
 public:
  using SampleCallback = std::function<void(const ImuSample&)>;
  /// Every chunk of bytes read from the port, with its receive time (for the raw log), and
  /// a marker when a new stream starts (bytes empty, `stream_start` true).
  using RawCallback =
      std::function<void(std::span<const std::uint8_t> bytes,
                         std::chrono::steady_clock::time_point when, bool stream_start)>;
  using EventCallback = std::function<void(LinkState state, const std::string& message)>;

  explicit Acquisition(AcquisitionSettings settings);
  ~Acquisition();  ///< stop()
  Acquisition(const Acquisition&) = delete;
  Acquisition& operator=(const Acquisition&) = delete;

  void on_sample(SampleCallback cb) { on_sample_ = std::move(cb); }
  void on_raw(RawCallback cb) { on_raw_ = std::move(cb); }
  void on_event(EventCallback cb) { on_event_ = std::move(cb); }

  /// Opens the port on the calling thread (so a missing port or a permission problem throws
  /// InputError right here), then negotiates and streams on the acquisition thread.
  void start();
  /// Tells the board "stop" (best effort), closes the port and joins the thread. Idempotent.
  void stop();

  LinkState state() const { return state_.load(); }
  AcquisitionStats stats() const;
  /// The reason for kFailed, one line naming the port ("" otherwise).
  std::string error() const;
  const AcquisitionSettings& settings() const { return settings_; }

 private:
  struct Session;
  class Talker;
  using Clock = std::chrono::steady_clock;

  /// The acquisition thread: connect, stream, reconnect after a lost link, until stopped.
  void run();
  /// Opens the port unless it is open (after a lost link it is reopened).
  void open_port();
  /// If an RN-41 answers "$$$": query its link, connect it if needed, leave command mode.
  bool connect_rn41(Talker& talk);
  /// "stop" the board, then send the configured period, range, filter, format, mode and imus;
  /// returns the device settings the board confirmed.
  protocol::DeviceConfig configure_board(Talker& talk);
  /// "start"; keeps what followed "OK start" and readies the decoder.
  void start_stream(Talker& talk, const protocol::DeviceConfig& device);
  /// The stream is up: statistics and the kStreaming event.
  void announce_stream(const protocol::DeviceConfig& device, bool rn41, bool reconnected);
  /// The read loop: returns when stop is requested, throws when the link is lost; the first
  /// good frame resets `failures` (a stream that starts but never delivers counts as failed).
  void read_stream(int& failures);
  /// One chunk to the raw callback, the decoder and the sample callback, then the statistics;
  /// true if it held a good frame.
  bool deliver(std::span<const std::uint8_t> chunk, Clock::time_point now);
  /// samples_per_s over `elapsed`; `samples_at_start` becomes the current count.
  void update_rate(Clock::duration elapsed, std::uint64_t& samples_at_start);
  /// Throws the lost-link error for `data_timeout` without a good frame.
  [[noreturn]] void fail_data_timeout(std::uint64_t bytes_since_good) const;
  /// After a lost link: kReconnecting and the delay (true), or kFailed with error() once
  /// `failures` exceeds max_reconnects (false).
  bool retry_after_link_loss(const std::exception& e, int failures);
  /// Tells the board "stop" (best effort) and closes the port.
  void stop_board();
  void set_state(LinkState s, const std::string& message);

  AcquisitionSettings settings_;
  SampleCallback on_sample_;
  RawCallback on_raw_;
  EventCallback on_event_;
  std::unique_ptr<Session> session_;
  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<LinkState> state_{LinkState::kIdle};
  mutable std::mutex mutex_;
  AcquisitionStats stats_;
  std::string error_;
};

}  // namespace armtrack::io
