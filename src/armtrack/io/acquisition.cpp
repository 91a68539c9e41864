#include "armtrack/io/acquisition.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/io/serial_port.hpp"

namespace armtrack::io {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

const char* to_string(LinkState s) {
  switch (s) {
    case LinkState::kIdle:
      return "idle";
    case LinkState::kOpening:
      return "opening";
    case LinkState::kNegotiating:
      return "negotiating";
    case LinkState::kStreaming:
      return "streaming";
    case LinkState::kReconnecting:
      return "reconnecting";
    case LinkState::kStopped:
      return "stopped";
    case LinkState::kFailed:
      return "failed";
  }
  return "?";
}

namespace {
/// A lost link: the acquisition reconnects.
struct LinkError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string rate_text(double hz) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", hz);
  return b;
}

std::string seconds_text(milliseconds ms) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f s", static_cast<double>(ms.count()) / 1000.0);
  return b;
}
}  // namespace

struct Acquisition::Session {
  std::unique_ptr<SerialPort> port;
  protocol::Decoder decoder;
  std::string rx;                      // text seen while negotiating
  std::uint64_t rx_bytes = 0;          // bytes seen while waiting for the current answer
  std::vector<std::uint8_t> leftover;  // bytes after "OK start"
  protocol::DeviceConfig device;
  std::vector<protocol::RawFrame> frames;  // decoded from the latest chunk
};

Acquisition::Acquisition(AcquisitionSettings settings) : settings_(std::move(settings)) {
  if (settings_.imu_count < 1 || settings_.imu_count > protocol::kMaxSensors)
    throw UsageError("imu count must be 1..4");
  session_ = std::make_unique<Session>();
  session_->device.gyro_range = settings_.gyro_range;
  session_->device.sample_period_us = settings_.sample_period_us;
}

Acquisition::~Acquisition() {
  stop();
}

void Acquisition::set_state(LinkState s, const std::string& message) {
  state_.store(s);
  {
    std::lock_guard lock(mutex_);
    stats_.state = s;
    if (!message.empty()) stats_.last_event = message;
  }
  if (on_event_) on_event_(s, message);
}

AcquisitionStats Acquisition::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string Acquisition::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void Acquisition::start() {
  if (thread_.joinable()) return;
  set_state(LinkState::kOpening, "opening " + settings_.port);
  session_->port = std::make_unique<SerialPort>(settings_.port, settings_.baud);
  stop_requested_ = false;
  thread_ = std::thread([this] { run(); });
}

void Acquisition::stop() {
  stop_requested_ = true;
  if (thread_.joinable()) thread_.join();
}

// Waits until `rx` contains `token` (returns its position) or the timeout; throws LinkError.
class Acquisition::Talker {
 public:
  Talker(SerialPort& port, std::string& rx, std::uint64_t& rx_bytes, const std::atomic<bool>& stop)
      : port_(port), rx_(rx), rx_bytes_(rx_bytes), stop_(stop) {}

  // Returns the position of the first of `tokens` found, and which one, or -1 on timeout.
  std::pair<std::size_t, int> wait_any(std::initializer_list<const char*> tokens,
                                       milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    std::uint8_t buf[512];
    for (;;) {
      int k = 0;
      for (const char* t : tokens) {
        const auto pos = rx_.find(t);
        if (pos != std::string::npos) {
          rx_bytes_ = 0;  // what came before an expected answer was not garbage
          return {pos, k};
        }
        ++k;
      }
      const auto now = Clock::now();
      if (now >= deadline || stop_) return {std::string::npos, -1};
      const auto left = std::chrono::duration_cast<milliseconds>(deadline - now);
      const std::size_t n =
          port_.read_some(buf, std::min(left, milliseconds(50)) + milliseconds(1));
      rx_.append(reinterpret_cast<const char*>(buf), n);
      rx_bytes_ += n;
      if (tap_ && n > 0) tap_(std::span<const std::uint8_t>(buf, n));
      if (rx_.size() > 65536) rx_.erase(0, rx_.size() - 4096);
    }
  }

  void send(const std::string& text) {
    rx_.clear();
    port_.write(text);
  }

  // "OK ..." line of a board command, or throws.
  std::string command(const std::string& cmd, const char* ok_token, milliseconds timeout) {
    send(cmd + "\r");
    const auto [pos, which] = wait_any({ok_token, "ERR"}, timeout);
    if (which < 0) throw LinkError(no_answer("'" + cmd + "'", timeout));
    const auto deadline = Clock::now() + timeout;
    std::uint8_t buf[256];
    while (rx_.find('\n', pos) == std::string::npos && Clock::now() < deadline && !stop_) {
      const std::size_t n = port_.read_some(buf, milliseconds(50));
      rx_.append(reinterpret_cast<const char*>(buf), n);
      if (tap_ && n > 0) tap_(std::span<const std::uint8_t>(buf, n));
    }
    std::string line = rx_.substr(pos, rx_.find('\n', pos) - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (which == 1) throw LinkError(port_.path() + ": the board rejected '" + cmd + "': " + line);
    return line;
  }

  /// Also hands every byte read to `tap` (empty: none): after a reconnect the board may still be
  /// streaming while the link is renegotiated, and those frames are data, not answers.
  void tap(std::function<void(std::span<const std::uint8_t>)> tap) { tap_ = std::move(tap); }

  std::string no_answer(const std::string& what, milliseconds timeout) const {
    if (rx_bytes_ > 0)
      return port_.path() + ": no valid answer to " + what + " (" + std::to_string(rx_bytes_) +
             " bytes of unrecognisable data — wrong baud rate? the port is at " +
             std::to_string(port_.baud()) + " baud)";
    return port_.path() + ": no answer to " + what + " within " + seconds_text(timeout) +
           " (board not responding; is it on, at " + std::to_string(port_.baud()) + " baud?)";
  }

 private:
  SerialPort& port_;
  std::string& rx_;
  std::uint64_t& rx_bytes_;
  const std::atomic<bool>& stop_;
  std::function<void(std::span<const std::uint8_t>)> tap_;
};

void Acquisition::run() {
  int failures = 0;
  bool ever_streamed = false;
  while (!stop_requested_) {
    try {
      open_port();
      set_state(LinkState::kNegotiating, "negotiating the link on " + settings_.port);
      SerialPort& port = *session_->port;
      port.flush_input();
      session_->rx_bytes = 0;
      Talker talk(port, session_->rx, session_->rx_bytes, stop_requested_);
      // After a reconnect, frames the board streams until it has answered 'stop' belong to the
      // recording (decoded and logged as the stream before the reconnect: the same format).
      if (ever_streamed && session_->decoder.format() == settings_.wire)
        talk.tap([this](std::span<const std::uint8_t> bytes) { deliver(bytes, Clock::now()); });
      const bool rn41 = connect_rn41(talk);
      const protocol::DeviceConfig device = configure_board(talk);
      start_stream(talk, device);
      announce_stream(device, rn41, ever_streamed);
      ever_streamed = true;
      read_stream(failures);
      break;  // stop requested
    } catch (const std::exception& e) {
      // LinkError, or InputError from the port (unplugged, hang-up, cannot reopen).
      if (stop_requested_) break;
      if (!retry_after_link_loss(e, ++failures)) return;
    }
  }
  stop_board();
  set_state(LinkState::kStopped, "stopped");
}

void Acquisition::open_port() {
  if (session_->port) return;
  set_state(LinkState::kOpening, "opening " + settings_.port);
  session_->port = std::make_unique<SerialPort>(settings_.port, settings_.baud);
}

bool Acquisition::connect_rn41(Talker& talk) {
  // An RN-41 in between? It answers "$$$" with "CMD".
  const milliseconds rt = settings_.response_timeout;
  talk.send("$$$");
  const bool rn41 = talk.wait_any({"CMD"}, rt).second == 0;
  if (!rn41) return false;
  talk.send("GK\r");
  auto [pos, which] = talk.wait_any({"1,", "0,"}, rt);
  if (which < 0) throw LinkError(talk.no_answer("'GK' (RN-41 link status)", rt));
  if (which == 1) {
    talk.send(settings_.rn41_address.empty() ? std::string("C\r")
                                             : "C," + settings_.rn41_address + "\r");
    if (talk.wait_any({"TRYING"}, rt).second < 0)
      throw LinkError(talk.no_answer("'C' (RN-41 connect)", rt));
    bool up = false;
    for (int i = 0; i < 10 && !up && !stop_requested_; ++i) {
      talk.send("GK\r");
      up = talk.wait_any({"1,"}, milliseconds(300)).second == 0;
    }
    if (!up) throw LinkError(settings_.port + ": the RN-41 could not connect to the board");
  }
  talk.send("---\r");
  if (talk.wait_any({"END"}, rt).second < 0)
    throw LinkError(talk.no_answer("'---' (RN-41 leave command mode)", rt));
  return true;
}

protocol::DeviceConfig Acquisition::configure_board(Talker& talk) {
  // The board may still be streaming from an earlier session.
  const milliseconds rt = settings_.response_timeout;
  talk.command("stop", "OK stop", rt);
  talk.tap({});  // the board has stopped streaming: what follows are answers
  protocol::DeviceConfig device = session_->device;
  if (!settings_.configure) return device;
  const std::string line =
      talk.command("period " + std::to_string(settings_.sample_period_us), "OK period_us=", rt);
  unsigned long period = 0;
  if (std::sscanf(line.c_str(), "OK period_us=%lu", &period) != 1 || period == 0)
    throw LinkError(settings_.port + ": unexpected answer to 'period': " + line);
  device.sample_period_us = static_cast<std::uint32_t>(period);
  device.gyro_range = settings_.gyro_range;
  talk.command("range " + std::to_string(static_cast<int>(settings_.gyro_range)), "OK range=",
               rt);
  talk.command("filter " + std::to_string(settings_.filter_log2_taps), "OK filter=", rt);
  talk.command("format " + std::string(protocol::to_string(settings_.wire.format)),
               "OK format=", rt);
  talk.command("mode " + std::string(protocol::to_string(settings_.wire.encoding)), "OK mode=",
               rt);
  talk.command("imus " + std::to_string(settings_.imu_count), "OK imus=", rt);
  return device;
}

void Acquisition::start_stream(Talker& talk, const protocol::DeviceConfig& device) {
  const milliseconds rt = settings_.response_timeout;
  Session& s = *session_;
  talk.send("start\r");
  const auto [spos, swhich] = talk.wait_any({"OK start\r\n"}, rt);
  if (swhich < 0) throw LinkError(talk.no_answer("'start'", rt));
  const std::size_t after = spos + std::string("OK start\r\n").size();
  s.leftover.assign(s.rx.begin() + static_cast<std::ptrdiff_t>(after), s.rx.end());
  s.rx.clear();
  s.device = device;
  // After a reconnect the board's counter usually continues: keeping the counter history
  // counts the frames missed meanwhile as lost.
  if (s.decoder.format() == settings_.wire)
    s.decoder.discard_buffered();
  else
    s.decoder.set_format(settings_.wire);
}

void Acquisition::announce_stream(const protocol::DeviceConfig& device, bool rn41,
                                  bool reconnected) {
  {
    std::lock_guard lock(mutex_);
    stats_.rn41 = rn41;
    stats_.device = device;
    if (reconnected) ++stats_.reconnects;
  }
  set_state(LinkState::kStreaming,
            std::string(reconnected ? "reconnected: " : "streaming: ") +
                std::string(protocol::to_string(settings_.wire.format)) + " " +
                std::string(protocol::to_string(settings_.wire.encoding)) + " at " +
                rate_text(device.rate_hz()) + " Hz" + (rn41 ? " via RN-41" : ""));
}

void Acquisition::read_stream(int& failures) {
  Session& s = *session_;
  std::uint8_t buf[4096];
  auto now = Clock::now();
  if (on_raw_) on_raw_({}, now, true);
  auto last_good = now;
  auto rate_t0 = now;
  std::uint64_t rate_n0 = 0, bytes_since_good = 0;
  std::span<const std::uint8_t> chunk(s.leftover);
  for (;;) {
    if (!chunk.empty()) {
      bytes_since_good += chunk.size();
      if (deliver(chunk, now)) {
        last_good = now;
        bytes_since_good = 0;
        failures = 0;  // the link works again: the reconnect budget is whole
      }
    }
    if (stop_requested_) return;
    now = Clock::now();
    if (now - rate_t0 >= std::chrono::seconds(1)) {
      update_rate(now - rate_t0, rate_n0);
      rate_t0 = now;
    }
    if (now - last_good > settings_.data_timeout) fail_data_timeout(bytes_since_good);
    const std::size_t n = s.port->read_some(buf, milliseconds(100));
    now = Clock::now();
    chunk = std::span<const std::uint8_t>(buf, n);
  }
}

bool Acquisition::deliver(std::span<const std::uint8_t> chunk, Clock::time_point now) {
  Session& s = *session_;
  if (on_raw_) on_raw_(chunk, now, false);
  s.frames.clear();
  s.decoder.feed(chunk, s.frames);
  for (const auto& f : s.frames) {
    ImuSample x = protocol::to_imu_sample(f, s.device, settings_.wire.format);
    x.host_time = now;
    if (on_sample_) on_sample_(x);
  }
  const auto& d = s.decoder.stats();
  std::lock_guard lock(mutex_);
  stats_.samples += s.frames.size();
  stats_.bytes += chunk.size();
  stats_.lost_frames = d.lost_frames;
  stats_.crc_errors = d.crc_errors;
  stats_.resyncs = d.resyncs;
  stats_.bytes_skipped = d.bytes_skipped;
  return !s.frames.empty();
}

void Acquisition::update_rate(Clock::duration elapsed, std::uint64_t& samples_at_start) {
  std::lock_guard lock(mutex_);
  stats_.samples_per_s = static_cast<double>(stats_.samples - samples_at_start) /
                         std::chrono::duration<double>(elapsed).count();
  samples_at_start = stats_.samples;
}

void Acquisition::fail_data_timeout(std::uint64_t bytes_since_good) const {
  if (bytes_since_good > 0)
    throw LinkError(settings_.port + ": " + std::to_string(bytes_since_good) + " bytes in " +
                     seconds_text(settings_.data_timeout) +
                     " but no valid frame (wrong baud rate or format?)");
  throw LinkError(settings_.port + ": no data for " + seconds_text(settings_.data_timeout) +
                   " (device stopped streaming)");
}

bool Acquisition::retry_after_link_loss(const std::exception& e, int failures) {
  {
    std::lock_guard lock(mutex_);
    stats_.samples_per_s = 0;
  }
  session_->port.reset();  // reopen, as after unplugging a dongle
  if (settings_.max_reconnects >= 0 && failures > settings_.max_reconnects) {
    const std::string msg =
        std::string(e.what()) +
        (settings_.max_reconnects > 0
             ? "; gave up after " + std::to_string(settings_.max_reconnects) +
                   " reconnect attempts"
             : "");
    {
      std::lock_guard lock(mutex_);
      error_ = msg;
    }
    set_state(LinkState::kFailed, msg);
    return false;
  }
  set_state(LinkState::kReconnecting,
            std::string(e.what()) + "; reconnecting (attempt " + std::to_string(failures) +
                (settings_.max_reconnects >= 0 ? " of " + std::to_string(settings_.max_reconnects)
                                               : std::string()) +
                ")");
  const auto until = Clock::now() + settings_.reconnect_delay;
  while (!stop_requested_ && Clock::now() < until) std::this_thread::sleep_for(milliseconds(20));
  return true;
}

void Acquisition::stop_board() {
  if (!session_->port) return;
  try {
    session_->port->write(std::string("stop\r"));
  } catch (const std::exception&) {
    // best effort: the board may be gone
  }
  session_->port.reset();
}

}  // namespace armtrack::io
