#include "armtrack/sim/virtual_device.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>

#include "armtrack/core/error.hpp"
#include "armtrack/firmware/adis16350_regs.hpp"
#include "armtrack/protocol/decoder.hpp"

namespace armtrack::sim {

struct VirtualBoard::Impl final : firmware::Spi, firmware::Uart, firmware::Adc, firmware::Tick {
  Impl(BoardSource& src, const firmware::FirmwareSettings& settings)
      : source(src), fw(firmware::Hal{*this, *this, *this, *this}, settings) {}

  const BoardReading& reading_now() {
    const double t = static_cast<double>(now) * 1e-6;
    if (!have_reading || t > reading_t) {
      reading = source.sample(t);
      reading_t = t;
      have_reading = true;
    }
    return reading;
  }

  std::uint16_t transfer(std::uint8_t cs, std::uint16_t mosi) override {
    if (cs >= source.imu_count() || cs >= imus.size())
      return firmware::adis16350::kNoDevice;  // nothing on that CS
    const BoardReading& r = reading_now();
    return imus[cs].transfer(mosi, r.imu[cs], reading_t);
  }
  std::size_t write(const std::uint8_t* data, std::size_t n) override {
    const std::size_t k = std::min(n, writable());
    tx.insert(tx.end(), data, data + k);
    return k;
  }
  std::size_t writable() override { return tx.size() < tx_cap ? tx_cap - tx.size() : 0; }
  int read() override {
    if (rx.empty()) return -1;
    const int c = rx.front();
    rx.pop_front();
    return c;
  }
  std::uint16_t convert(std::uint8_t channel) override {
    return channel == firmware::kCableAdcChannel ? cable.convert(reading_now().cable_mm) : 0;
  }
  std::uint64_t now_us() override { return now; }

  BoardSource& source;
  std::array<Adis16350Model, kMaxImus> imus{};
  CableAdcModel cable;
  std::uint64_t now = 0;
  bool have_reading = false;
  double reading_t = 0.0;
  BoardReading reading;
  std::deque<std::uint8_t> rx;
  std::vector<std::uint8_t> tx;
  std::size_t tx_cap = 16384;
  firmware::Firmware fw;
};

VirtualBoard::VirtualBoard(BoardSource& source, const firmware::FirmwareSettings& settings)
    : impl_(std::make_unique<Impl>(source, settings)) {
  impl_->fw.init();
}
VirtualBoard::~VirtualBoard() = default;

void VirtualBoard::advance_to(std::uint64_t t_us) {
  Impl& b = *impl_;
  for (std::uint64_t wake = b.fw.next_wakeup_us(); wake <= t_us; wake = b.fw.next_wakeup_us()) {
    b.now = std::max(b.now, wake);
    b.fw.poll();
  }
  b.now = std::max(b.now, t_us);
  b.fw.poll();
}

void VirtualBoard::receive(std::span<const std::uint8_t> bytes) {
  impl_->rx.insert(impl_->rx.end(), bytes.begin(), bytes.end());
}

void VirtualBoard::take_output(std::vector<std::uint8_t>& out) {
  out.insert(out.end(), impl_->tx.begin(), impl_->tx.end());
  impl_->tx.clear();
}

std::uint64_t VirtualBoard::now_us() const {
  return impl_->now;
}
std::uint64_t VirtualBoard::next_wakeup_us() const {
  return impl_->fw.next_wakeup_us();
}
const firmware::Firmware& VirtualBoard::firmware() const {
  return impl_->fw;
}
void VirtualBoard::set_observer(firmware::FrameObserver* observer) {
  impl_->fw.set_observer(observer);
}
Adis16350Model& VirtualBoard::imu(int i) {
  return impl_->imus.at(static_cast<std::size_t>(i));
}
void VirtualBoard::set_uart_buffer(std::size_t bytes) {
  impl_->tx_cap = bytes;
}

std::vector<std::uint8_t> run_offline(BoardSource& source,
                                      const firmware::FirmwareSettings& settings, double seconds) {
  VirtualBoard board(source, settings);
  std::vector<std::uint8_t> out;
  const auto end_us = static_cast<std::uint64_t>(std::llround(seconds * 1e6));
  constexpr std::uint64_t kChunkUs = 50000;  // well inside the UART buffer at any rate
  for (std::uint64_t t = 0; t < end_us;) {
    t = std::min(end_us, t + kChunkUs);
    board.advance_to(t - 1);  // samples at times < seconds
    board.take_output(out);
  }
  return out;
}

std::vector<ImuSample> simulate_samples(BoardSource& source,
                                        const firmware::FirmwareSettings& settings,
                                        double seconds) {
  const std::vector<std::uint8_t> bytes = run_offline(source, settings, seconds);
  protocol::Decoder decoder(settings.wire);
  std::vector<protocol::RawFrame> frames;
  decoder.feed(bytes, frames);
  protocol::DeviceConfig config;
  config.gyro_range = settings.gyro_range;
  config.sample_period_us = settings.sample_period_us;
  std::vector<ImuSample> samples;
  samples.reserve(frames.size());
  for (const auto& f : frames)
    samples.push_back(protocol::to_imu_sample(f, config, settings.wire.format));
  return samples;
}

// ---------------------------------------------------------------------------------------------

namespace {

speed_t speed_of(unsigned baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      return B115200;
  }
}

struct CallbackObserver final : firmware::FrameObserver {
  const VirtualDevice::FrameCallback* cb = nullptr;
  const VirtualDevice::FrameCallback* dropped = nullptr;
  const firmware::Firmware* fw = nullptr;
  std::uint32_t frames = 0;
  void on_frame(const protocol::RawFrame& f, protocol::WireFormat) override {
    ++frames;
    if (cb && *cb) (*cb)(f, fw->settings());
  }
  void on_dropped(const protocol::RawFrame& f) override {
    if (dropped && *dropped) (*dropped)(f, fw->settings());
  }
};

}  // namespace

VirtualDevice::VirtualDevice(BoardSource& source, VirtualDeviceSettings settings)
    : source_(source), settings_(std::move(settings)) {}

VirtualDevice::~VirtualDevice() {
  stop();
}

void VirtualDevice::start() {
  if (running_) return;
  injector_ = std::make_unique<LinkFaultInjector>(settings_.link_faults);
  master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_fd_ < 0 || ::grantpt(master_fd_) != 0 || ::unlockpt(master_fd_) != 0)
    throw InputError(std::string("cannot create a pseudo-terminal: ") + std::strerror(errno));
  char name[128];
  if (::ptsname_r(master_fd_, name, sizeof name) != 0)
    throw InputError(std::string("cannot name the pseudo-terminal: ") + std::strerror(errno));
  slave_path_ = name;
  // Keep one slave descriptor open ourselves: the pty then survives clients coming and going
  // (no hang-up, no EIO), like a serial port that is always there.
  slave_keep_fd_ = ::open(name, O_RDWR | O_NOCTTY);
  if (slave_keep_fd_ >= 0) {
    termios tio{};
    if (::tcgetattr(slave_keep_fd_, &tio) == 0) {
      ::cfmakeraw(&tio);
      const speed_t sp = speed_of(settings_.baud ? settings_.baud : 115200);
      ::cfsetispeed(&tio, sp);
      ::cfsetospeed(&tio, sp);
      ::tcsetattr(slave_keep_fd_, TCSANOW, &tio);
    }
  }
  ::fcntl(master_fd_, F_SETFL, ::fcntl(master_fd_, F_GETFL) | O_NONBLOCK);
  if (::pipe(wake_pipe_) != 0)
    throw InputError(std::string("cannot create a pipe: ") + std::strerror(errno));
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void VirtualDevice::stop() {
  if (running_.exchange(false)) {
    const char c = 'x';
    [[maybe_unused]] const auto n = ::write(wake_pipe_[1], &c, 1);
  }
  if (thread_.joinable()) thread_.join();
  for (int* fd : {&master_fd_, &slave_keep_fd_, &wake_pipe_[0], &wake_pipe_[1]}) {
    if (*fd >= 0) ::close(*fd);
    *fd = -1;
  }
}

VirtualDeviceStats VirtualDevice::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

void VirtualDevice::run() {
  using Clock = std::chrono::steady_clock;
  VirtualBoard board(source_, settings_.firmware);
  CallbackObserver observer;
  observer.cb = &on_frame_;
  observer.dropped = &on_dropped_;
  observer.fw = &board.firmware();
  board.set_observer(&observer);
  Rn41Model rn41(settings_.rn41_connected);
  const speed_t want = speed_of(settings_.baud);
  std::uint32_t garble_state = 12345;
  bool link_dropped = false;
  const auto t0 = Clock::now();
  std::vector<std::uint8_t> in, to_board, to_pc, from_board;
  std::deque<std::uint8_t> outq;  // bytes waiting for room in the pty
  std::uint8_t buf[4096];

  while (running_) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto now_us = static_cast<std::uint64_t>(elapsed * 1e6);
    const bool stalled = elapsed >= settings_.stall_after_s;
    if (!link_dropped && elapsed >= settings_.drop_link_after_s) {
      rn41.drop_link();
      link_dropped = true;
    }
    if (injector_->disconnect_due(elapsed) && settings_.rn41) rn41.drop_link();
    bool mismatch = false;
    if (settings_.baud != 0) {
      termios tio{};
      if (::tcgetattr(master_fd_, &tio) == 0) mismatch = ::cfgetospeed(&tio) != want;
    }

    in.clear();
    for (;;) {
      const ssize_t n = ::read(master_fd_, buf, sizeof buf);
      if (n <= 0) break;
      in.insert(in.end(), buf, buf + n);
    }
    const std::size_t in_bytes = in.size();
    if (mismatch) garble(in, garble_state);
    to_board.clear();
    to_pc.clear();
    if (settings_.rn41) {
      rn41.from_pc(in.data(), in.size(), to_board, to_pc);
    } else {
      to_board = in;
    }
    from_board.clear();
    if (!stalled) {
      board.receive(to_board);
      board.advance_to(now_us);
      board.take_output(from_board);
    }
    if (settings_.rn41) {
      rn41.from_board(from_board.data(), from_board.size(), to_pc);
    } else {
      to_pc.insert(to_pc.end(), from_board.begin(), from_board.end());
    }
    std::uint64_t dropped = settings_.rn41 && !rn41.connected() ? from_board.size() : 0;
    if (mismatch) garble(to_pc, garble_state);
    injector_->process(to_pc, elapsed, board.firmware().settings().wire);
    outq.insert(outq.end(), to_pc.begin(), to_pc.end());
    while (!outq.empty()) {
      const std::size_t k = std::min(outq.size(), sizeof buf);
      std::copy_n(outq.begin(), k, buf);
      const ssize_t w = ::write(master_fd_, buf, k);
      if (w <= 0) break;
      outq.erase(outq.begin(), outq.begin() + w);
    }
    if (outq.size() > 65536) {  // nobody reads: drop like a serial line does
      dropped += outq.size();
      outq.clear();
    }
    {
      std::lock_guard lock(stats_mutex_);
      stats_.bytes_from_pc += in_bytes;
      stats_.bytes_to_pc += to_pc.size();
      stats_.bytes_dropped += dropped;
      stats_.frames_sent = observer.frames;
      stats_.link_up = !settings_.rn41 || rn41.connected();
      stats_.baud_mismatch = mismatch;
      stats_.link_faults = injector_->stats();
    }

    // Sleep until the next sample is due, a byte arrives or stop() wakes us.
    const double next_s = static_cast<double>(board.next_wakeup_us()) * 1e-6;
    // A stalled board's next sample never comes (its clock is not advanced): just poll the PC.
    double wait = stalled ? 0.005 : std::clamp(next_s - elapsed, 0.0, 0.005);
    if (!outq.empty()) wait = std::min(wait, 0.001);
    pollfd fds[2] = {{master_fd_, POLLIN, 0}, {wake_pipe_[0], POLLIN, 0}};
    const timespec ts{0, static_cast<long>(wait * 1e9)};
    ::ppoll(fds, 2, &ts, nullptr);
  }
}

}  // namespace armtrack::sim
