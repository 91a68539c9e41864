// `armtrack record --port DEV --duration S --output PATH`: acquires from the sensor board (real
// port or the emulator's pty) and writes PATH.csv (IMU CSV, SI), PATH.txt (the thesis' text
// format) and PATH.atlog (crash-safe raw log; `armtrack convert` turns it into the same CSV).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "armtrack/app/board_options.hpp"
#include "armtrack/app/command.hpp"
#include "armtrack/app/retention_options.hpp"
#include "armtrack/io/session_recorder.hpp"

namespace armtrack::app {
namespace {

struct RecordOptions {
  std::string port;
  double duration = 0;
  std::string output;
  unsigned baud = 115200;
  std::string segments;
  std::string rn41_address;
  double timeout = 2.0;
  int reconnects = 3;
  io::RetentionPolicy retention;  // off by default: --output may be any folder
};

std::vector<std::string> split_segments(const std::string& text, int imus) {
  std::vector<std::string> segs;
  if (text.empty()) {
    for (int i = 0; i < imus; ++i) segs.push_back(imus == 1 ? "" : "imu" + std::to_string(i));
    return segs;
  }
  std::stringstream in(text);
  std::string s;
  while (std::getline(in, s, ',')) {
    if (!io::valid_segment_name(s))
      throw UsageError("--segments: '" + s + "' is not a segment name (letters, digits, '_', '-')");
    segs.push_back(s);
  }
  if (static_cast<int>(segs.size()) != imus)
    throw UsageError("--segments needs one name per IMU (" + std::to_string(imus) + ")");
  return segs;
}

int run_record(const BoardOptions& board, const RecordOptions& o) {
  board.check();
  if (o.duration < 0) throw UsageError("--duration must be positive");
  const io::SessionPaths paths = io::session_paths(o.output);
  io::AcquisitionSettings as;
  as.port = o.port;
  as.baud = o.baud;
  as.wire = board.wire();
  as.sample_period_us = board.period_us();
  as.gyro_range = board.range();
  as.filter_log2_taps = board.filter;
  as.imu_count = board.imus;
  as.rn41_address = o.rn41_address;
  as.data_timeout = std::chrono::milliseconds(std::lround(o.timeout * 1000));
  as.max_reconnects = o.reconnects;

  io::SessionConfig config;
  config.wire = as.wire;
  config.imu_count = board.imus;
  config.segments = split_segments(o.segments, board.imus);
  config.port = o.port;
  const std::uint64_t max_rows =
      o.duration > 0
          ? static_cast<std::uint64_t>(std::llround(o.duration * 1e6 / as.sample_period_us))
          : UINT64_MAX;

  config.max_rows = max_rows == UINT64_MAX ? 0 : max_rows;
  io::SessionRecorder rec(as, paths, config, max_rows);
  housekeep_recordings("record", paths.log.parent_path(), o.retention, paths.log);
  rec.on_event([](io::LinkState state, const std::string& msg) {
    if (state == io::LinkState::kReconnecting || state == io::LinkState::kStreaming)
      std::fprintf(stderr, "\narmtrack record: %s\n", msg.c_str());
  });
  auto last_print = std::chrono::steady_clock::now();
  rec.start();

  const bool tty = ::isatty(2);
  while (!interrupted() && !rec.done()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto now = std::chrono::steady_clock::now();
    if (now - last_print >= std::chrono::seconds(1)) {
      last_print = now;
      const auto st = rec.stats();
      std::fprintf(stderr,
                   "%srecord: %s, %.1f samples/s, %llu samples, %llu lost, %llu CRC errors%s",
                   tty ? "\r" : "", io::to_string(st.state), st.samples_per_s,
                   static_cast<unsigned long long>(rec.rows()),
                   static_cast<unsigned long long>(st.lost_frames),
                   static_cast<unsigned long long>(st.crc_errors), tty ? "   " : "\n");
    }
  }
  rec.stop();
  const auto st = rec.stats();
  if (tty) std::fprintf(stderr, "\n");
  rec.finish();
  std::fprintf(stderr,
               "armtrack record: %llu samples -> %s, %s, %s; %llu lost frames, %llu CRC errors, "
               "%u reconnects\n",
               static_cast<unsigned long long>(rec.rows()), paths.csv.c_str(),
               paths.txt.c_str(), paths.log.c_str(),
               static_cast<unsigned long long>(st.lost_frames),
               static_cast<unsigned long long>(st.crc_errors), st.reconnects);
  return 0;
}

const Registration reg{
    "record", "Record from the sensor board: PATH.csv (SI), PATH.txt (thesis), PATH.atlog (raw)",
    [](CLI::App& sub) {
      auto board = std::make_shared<BoardOptions>();
      auto o = std::make_shared<RecordOptions>();
      sub.add_option("--port", o->port, "Serial device (/dev/rfcomm0, /dev/ttyUSB0, a pty)")
          ->required();
      sub.add_option("--duration", o->duration,
                     "Seconds of device time to record (default: until Ctrl-C)");
      sub.add_option("--output", o->output,
                     "Output stem: PATH.csv, PATH.txt, PATH.atlog (an extension is stripped)")
          ->required();
      sub.add_option("--baud", o->baud, "Baud rate")->capture_default_str();
      add_board_options(sub, board);
      sub.add_option("--segments", o->segments,
                     "CSV column prefix per IMU, comma-separated (e.g. forearm,upper_arm)");
      sub.add_option("--rn41-address", o->rn41_address, "Remote address for the RN-41's C,<addr>");
      sub.add_option("--timeout", o->timeout, "Seconds without a good frame = link lost")
          ->capture_default_str();
      sub.add_option("--reconnects", o->reconnects,
                     "Reconnect attempts in a row before giving up (-1 = forever)")
          ->capture_default_str();
      add_retention_options(sub, o->retention);
      return [board, o] { return run_record(*board, *o); };
    }};

}  // namespace
}  // namespace armtrack::app
