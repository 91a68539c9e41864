#include "armtrack/firmware/firmware.hpp"

#include "armtrack/protocol/encoder.hpp"

namespace armtrack::firmware {
namespace {

// Fixed-capacity text for replies (no heap, no printf).
struct Text {
  static constexpr std::size_t kCap = 160;
  char data[kCap + 1];
  std::size_t n = 0;
  Text& s(const char* str) {
    while (*str && n < kCap) data[n++] = *str++;
    return *this;
  }
  Text& u(std::uint64_t v) {
    char d[20];
    int k = 0;
    do {
      d[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v > 0);
    while (k > 0 && n < kCap) data[n++] = d[--k];
    return *this;
  }
  const char* c_str() {
    data[n] = '\0';
    return data;
  }
  // v/100 with two decimals.
  Text& centi(std::uint64_t v) {
    u(v / 100).s(".");
    if (v % 100 < 10) s("0");
    return u(v % 100);
  }
};

bool equals(const char* a, std::size_t n, const char* b) {
  std::size_t i = 0;
  for (; i < n; ++i)
    if (b[i] != a[i]) return false;
  return b[i] == '\0';
}

// Parses an unsigned decimal with an optional fraction into value·10^6 (e.g. "96.34").
bool parse_micro(const char* p, std::size_t n, std::uint64_t& out) {
  std::uint64_t whole = 0, frac = 0, scale = 1000000;
  std::size_t i = 0;
  bool digits = false;
  for (; i < n && p[i] >= '0' && p[i] <= '9'; ++i) {
    if (whole > 100000000) return false;
    whole = whole * 10 + static_cast<std::uint64_t>(p[i] - '0');
    digits = true;
  }
  if (i < n && p[i] == '.') {
    for (++i; i < n && p[i] >= '0' && p[i] <= '9'; ++i) {
      digits = true;
      if (scale > 1) {
        scale /= 10;
        frac += static_cast<std::uint64_t>(p[i] - '0') * scale;
      }
    }
  }
  if (!digits || i != n) return false;
  out = whole * 1000000 + frac;
  return true;
}

bool parse_uint(const char* p, std::size_t n, std::uint32_t& out) {
  std::uint64_t micro;
  if (!parse_micro(p, n, micro) || micro % 1000000 != 0 || micro / 1000000 > 0xFFFFFFFFu)
    return false;
  out = static_cast<std::uint32_t>(micro / 1000000);
  return true;
}

}  // namespace

Firmware::Firmware(const Hal& hal, const FirmwareSettings& settings)
    : hal_(hal),
      settings_(settings),
      imus_{{{hal.spi, 0}, {hal.spi, 1}, {hal.spi, 2}, {hal.spi, 3}}} {}

void Firmware::init() {
  configure_imus();
  base_us_ = hal_.tick.now_us();
  counter_ = 0;
  if (!settings_.streaming) {
    send("\r\n");
    send_menu();
  }
}

void Firmware::configure_imus() {
  for (int i = 0; i < settings_.imu_count; ++i) {
    imus_[i].set_sample_period(settings_.sample_period_us);
    imus_[i].set_gyro_range(settings_.gyro_range);
    imus_[i].set_filter(settings_.filter_log2_taps);
  }
}

void Firmware::restart_sampler() {
  base_us_ = hal_.tick.now_us();
  counter_ = 0;
}

std::uint64_t Firmware::next_wakeup_us() const {
  return base_us_ + static_cast<std::uint64_t>(counter_) * settings_.sample_period_us;
}

void Firmware::poll() {
  for (int c = hal_.uart.read(); c >= 0; c = hal_.uart.read())
    handle_byte(static_cast<std::uint8_t>(c));
  const std::uint64_t now = hal_.tick.now_us();
  while (now >= next_wakeup_us()) {
    if (settings_.streaming) sample_and_send();
    ++counter_;
  }
}

void Firmware::sample_and_send() {
  const std::uint16_t cable = hal_.adc.convert(kCableAdcChannel);
  const bool thesis = settings_.wire.format == protocol::Format::kThesis;
  const int n = thesis ? 1 : settings_.imu_count;  // the thesis frame has no sensor id
  for (int i = 0; i < n; ++i) {
    const Adis16350Reading r = imus_[i].read();
    protocol::RawFrame f;
    f.counter = counter_;
    f.sensor_id = static_cast<std::uint8_t>(i);
    f.status = static_cast<std::uint16_t>(r.adis_status & protocol::status::kAdisMask);
    if (r.alarm) f.status |= protocol::status::kAlarm;
    if (r.stale) f.status |= protocol::status::kStale;
    if (overrun_pending_) f.status |= protocol::status::kOverrun;
    f.temp = r.temp;
    f.accel = r.accel;
    f.gyro = r.gyro;
    f.cable_adc = cable;
    std::uint8_t buf[protocol::kMaxFrameSize];
    const std::size_t len = protocol::encode(f, settings_.wire, buf);
    if (len == 0 || hal_.uart.writable() < len) {
      ++frames_dropped_;
      overrun_pending_ = true;
      if (observer_) observer_->on_dropped(f);
      continue;
    }
    hal_.uart.write(buf, len);
    overrun_pending_ = false;
    if (observer_) observer_->on_frame(f, settings_.wire);
  }
}

void Firmware::send(const char* text) {
  std::size_t n = 0;
  while (text[n]) ++n;
  // Text is never split: a reply that does not fit waits for nothing and is dropped.
  if (hal_.uart.writable() >= n) hal_.uart.write(reinterpret_cast<const std::uint8_t*>(text), n);
}

void Firmware::send_line(const char* text) {
  send(text);
  send("\r\n");
}

void Firmware::handle_byte(std::uint8_t c) {
  if (c == '$') return;
  if (c == '\n' && last_was_cr_) {
    last_was_cr_ = false;
    return;
  }
  last_was_cr_ = c == '\r';
  if (c == '\r' || c == '\n') {
    if (!settings_.streaming) send("\r\n");
    handle_line();
    line_n_ = 0;
    line_overflow_ = false;
    return;
  }
  if (c == 0x08 || c == 0x7F) {
    if (line_n_ > 0) {
      --line_n_;
      if (!settings_.streaming) send("\b \b");
    }
    return;
  }
  if (c < 0x20 || c > 0x7E) return;
  if (line_n_ < line_.size()) {
    line_[line_n_++] = static_cast<char>(c);
  } else {
    line_overflow_ = true;
  }
  if (!settings_.streaming) {
    const char echo[2] = {static_cast<char>(c), '\0'};
    send(echo);
  }
}

void Firmware::reply_ok(const char* what) {
  Text t;
  t.s("OK ").s(what);
  t.data[t.n] = '\0';
  send_line(t.data);
}

void Firmware::handle_line() {
  if (line_overflow_) {
    send_line("ERR line too long");
    return;
  }
  // Split "cmd arg".
  std::size_t b = 0;
  while (b < line_n_ && line_[b] == ' ') ++b;
  std::size_t e = b;
  while (e < line_n_ && line_[e] != ' ') ++e;
  std::size_t ab = e;
  while (ab < line_n_ && line_[ab] == ' ') ++ab;
  std::size_t ae = line_n_;
  while (ae > ab && line_[ae - 1] == ' ') --ae;
  const char* cmd = line_.data() + b;
  const std::size_t cn = e - b;
  const char* arg = line_.data() + ab;
  const std::size_t an = ae - ab;
  Text t;

  if (cn == 0 || equals(cmd, cn, "menu") || equals(cmd, cn, "?") || equals(cmd, cn, "help")) {
    send_menu();
  } else if (equals(cmd, cn, "start")) {
    settings_.streaming = true;
    reply_ok("start");
  } else if (equals(cmd, cn, "stop")) {
    settings_.streaming = false;
    reply_ok("stop");
  } else if (equals(cmd, cn, "status")) {
    send_status();
  } else if (equals(cmd, cn, "rate") || equals(cmd, cn, "period")) {
    std::uint64_t micro = 0;
    std::uint64_t period = 0;
    if (parse_micro(arg, an, micro) && micro > 0) {
      period = equals(cmd, cn, "rate") ? (1000000000000ull + micro / 2) / micro : micro / 1000000;
    }
    if (period < kMinPeriodUs || period > kMaxPeriodUs) {
      send_line("ERR rate must be 1..819.2 Hz (period 1221..1000000 us)");
      return;
    }
    if (period != settings_.sample_period_us) {
      settings_.sample_period_us = static_cast<std::uint32_t>(period);
      for (int i = 0; i < settings_.imu_count; ++i)
        imus_[i].set_sample_period(settings_.sample_period_us);
      restart_sampler();
    }
    t.s("period_us=").u(settings_.sample_period_us).s(" rate_hz=");
    t.centi((100000000ull + settings_.sample_period_us / 2) / settings_.sample_period_us).s("");
    t.data[t.n] = '\0';
    reply_ok(t.data);
  } else if (equals(cmd, cn, "range")) {
    std::uint32_t dps = 0;
    protocol::GyroRange r;
    if (!parse_uint(arg, an, dps) || !protocol::parse_gyro_range(static_cast<int>(dps), r)) {
      send_line("ERR range must be 75, 150 or 300 (deg/s)");
      return;
    }
    settings_.gyro_range = r;
    for (int i = 0; i < settings_.imu_count; ++i) imus_[i].set_gyro_range(r);
    t.s("range=").u(dps);
    t.data[t.n] = '\0';
    reply_ok(t.data);
  } else if (equals(cmd, cn, "filter")) {
    std::uint32_t m = 0;
    if (!parse_uint(arg, an, m) || m > 6) {
      send_line("ERR filter must be 0..6 (2^n taps)");
      return;
    }
    settings_.filter_log2_taps = static_cast<std::uint8_t>(m);
    for (int i = 0; i < settings_.imu_count; ++i) imus_[i].set_filter(settings_.filter_log2_taps);
    t.s("filter=").u(m);
    t.data[t.n] = '\0';
    reply_ok(t.data);
  } else if (equals(cmd, cn, "mode")) {
    protocol::Encoding enc;
    char word[8] = {};
    for (std::size_t i = 0; i < an && i < 7; ++i) word[i] = arg[i];
    if (an > 7 || !protocol::parse_encoding(word, enc)) {
      send_line("ERR mode must be ascii or binary");
      return;
    }
    settings_.wire.encoding = enc;
    t.s("mode=").s(word);
    t.data[t.n] = '\0';
    reply_ok(t.data);
  } else if (equals(cmd, cn, "format")) {
    protocol::Format fmt;
    char word[10] = {};
    for (std::size_t i = 0; i < an && i < 9; ++i) word[i] = arg[i];
    if (an > 9 || !protocol::parse_format(word, fmt)) {
      send_line("ERR format must be thesis or armtrack");
      return;
    }
    settings_.wire.format = fmt;
    t.s("format=").s(word);
    t.data[t.n] = '\0';
    reply_ok(t.data);
  } else if (equals(cmd, cn, "imus")) {
    std::uint32_t n = 0;
    if (!parse_uint(arg, an, n) || n < 1 || n > protocol::kMaxSensors) {
      send_line("ERR imus must be 1..4");
      return;
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      if (!imus_[i].probe()) {
        t.s("ERR no ADIS16350 answers on chip select ").u(i);
        t.data[t.n] = '\0';
        send_line(t.data);
        return;
      }
    }
    settings_.imu_count = static_cast<std::uint8_t>(n);
    configure_imus();
    t.s("imus=").u(n);
    t.data[t.n] = '\0';
    reply_ok(t.data);
  } else {
    send_line("ERR unknown command (empty line shows the menu)");
  }
}

void Firmware::send_status() {
  Text t;
  t.s("status fw=").s(kFirmwareVersion).s(" period_us=").u(settings_.sample_period_us);
  t.s(" range=").u(static_cast<unsigned>(settings_.gyro_range));
  t.s(" filter=").u(settings_.filter_log2_taps);
  t.s(" format=").s(settings_.wire.format == protocol::Format::kThesis ? "thesis" : "armtrack");
  t.s(" mode=").s(settings_.wire.encoding == protocol::Encoding::kAscii ? "ascii" : "binary");
  t.s(" imus=").u(settings_.imu_count).s(" streaming=").u(settings_.streaming ? 1 : 0);
  t.s(" counter=").u(counter_).s(" dropped=").u(frames_dropped_);
  t.data[t.n] = '\0';
  reply_ok(t.data);
}

void Firmware::send_menu() {
  const std::uint32_t period = settings_.sample_period_us;
  const bool ascii = settings_.wire.encoding == protocol::Encoding::kAscii;
  const bool thesis = settings_.wire.format == protocol::Format::kThesis;
  send_line("armtrack sensor board, firmware 1.0: ADIS16350 IMU(s), CS109AV hook-cable sensor");
  send_line(Text()
                .s("  rate <Hz> | period <us>   sample rate ... ")
                .centi((100000000ull + period / 2) / period)
                .s(" Hz (")
                .u(period)
                .s(" us)")
                .c_str());
  send_line(Text()
                .s("  range 75|150|300          gyro range .... ")
                .u(static_cast<unsigned>(settings_.gyro_range))
                .s(" deg/s")
                .c_str());
  send_line(Text()
                .s("  filter 0..6               ADIS filter ... ")
                .u(1u << settings_.filter_log2_taps)
                .s(" taps")
                .c_str());
  send_line(Text()
                .s("  mode ascii|binary         output ........ ")
                .s(ascii ? "ascii" : "binary")
                .c_str());
  send_line(Text()
                .s("  format thesis|armtrack    frame format .. ")
                .s(thesis ? "thesis" : "armtrack")
                .c_str());
  send_line(
      Text().s("  imus 1..4                 IMUs read ..... ").u(settings_.imu_count).c_str());
  send_line("  start | stop | status     (commands end with Enter)");
  send("> ");
}

}  // namespace armtrack::firmware
