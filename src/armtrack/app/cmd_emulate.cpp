// `armtrack emulate`: the sensor board (real firmware on register-level device models, behind an
// emulated RN-41) on a pseudo-terminal, in real time. Prints the pty path on stdout; open it with
// any terminal program (picocom -b 115200 PATH) or `armtrack record --port PATH`.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "armtrack/app/board_options.hpp"
#include "armtrack/app/command.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/sim/clean_motion_source.hpp"
#include "armtrack/sim/scenario.hpp"
#include "armtrack/sim/virtual_device.hpp"

namespace armtrack::app {
namespace {

struct EmulateOptions {
  double seconds = 0;
  bool no_rn41 = false;
  bool disconnected = false;
  unsigned baud = 115200;
  double drop_link_after = 0;
  double stall_after = 0;
  bool streaming = false;
  std::string scenario;
  std::uint64_t seed = 1;
  std::string truth;
  std::vector<std::string> faults;
  sim::LinkFaultSettings link;
};

struct TruthRow {
  protocol::RawFrame frame;
  protocol::DeviceConfig device;
};

void write_truth(const std::string& path, const std::vector<TruthRow>& rows) {
  io::CsvWriter w(path, {"t", "gx", "gy", "gz", "ax", "ay", "az", "temp", "cable_mm", "counter",
                         "sensor", "status"});
  for (const auto& r : rows) {
    const ImuSample s = protocol::to_imu_sample(r.frame, r.device, protocol::Format::kArmtrack);
    w.row({s.t, s.gyr.x(), s.gyr.y(), s.gyr.z(), s.acc.x(), s.acc.y(), s.acc.z(), s.temp_c,
           s.cable_mm, static_cast<double>(s.counter), static_cast<double>(s.sensor_id),
           static_cast<double>(s.status)});
  }
  w.commit();
}

int run_emulate(const BoardOptions& board, const EmulateOptions& o) {
  sim::VirtualDeviceSettings vs;
  vs.firmware = board.firmware();
  vs.firmware.streaming = o.streaming;
  vs.rn41 = !o.no_rn41;
  vs.rn41_connected = !o.disconnected;
  vs.baud = o.baud;
  if (o.drop_link_after > 0) vs.drop_link_after_s = o.drop_link_after;
  if (o.stall_after > 0) vs.stall_after_s = o.stall_after;
  vs.link_faults = o.link;
  for (const auto& f : o.faults) vs.link_faults.faults.push_back(sim::parse_link_fault(f));
  if (!(vs.link_faults.every_s > 0)) throw UsageError("--fault-every must be > 0");
  if (vs.link_faults.garbage_bytes < 1 || vs.link_faults.drop_bytes < 1)
    throw UsageError("--fault-garbage-bytes and --fault-drop-bytes must be >= 1");

  // The board samples either a scenario of sim/ (motion + the realistic error models) or the
  // clean built-in motion.
  sim::CleanMotionParams mp;
  mp.imu_count = board.imus;
  sim::CleanMotionSource clean(mp);
  std::unique_ptr<sim::Scenario> scenario;
  if (!o.scenario.empty()) {
    sim::ScenarioOptions so;
    so.seed = o.seed;
    scenario = sim::make_scenario(o.scenario, so);
  }
  sim::BoardSource& source = scenario ? scenario->source() : clean;
  if (source.imu_count() < board.imus)
    throw UsageError("--imus " + std::to_string(board.imus) + ": the scenario has " +
                     std::to_string(source.imu_count()) + " IMU(s)");
  sim::VirtualDevice dev(source, vs);
  std::mutex mutex;
  std::vector<TruthRow> truth;
  if (!o.truth.empty()) {
    dev.on_frame([&](const protocol::RawFrame& f, const firmware::FirmwareSettings& s) {
      protocol::DeviceConfig c;
      c.gyro_range = s.gyro_range;
      c.sample_period_us = s.sample_period_us;
      std::lock_guard lock(mutex);
      truth.push_back({f, c});
    });
  }
  dev.start();
  std::printf("%s\n", dev.slave_path().c_str());
  std::fflush(stdout);
  std::fprintf(stderr,
               "armtrack emulate: sensor board on %s (%u baud 8N1%s); e.g. picocom -b %u %s; "
               "Enter shows the menu; Ctrl-C stops\n",
               dev.slave_path().c_str(), o.baud ? o.baud : 115200,
               vs.rn41 ? (vs.rn41_connected ? ", RN-41 link up" : ", RN-41 link down") : "",
               o.baud ? o.baud : 115200, dev.slave_path().c_str());

  const auto t0 = std::chrono::steady_clock::now();
  while (!interrupted()) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.seconds > 0 && el >= o.seconds) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  dev.stop();
  const auto st = dev.stats();
  std::fprintf(stderr, "armtrack emulate: sent %u frames, %llu bytes to the PC\n", st.frames_sent,
               static_cast<unsigned long long>(st.bytes_to_pc));
  if (!vs.link_faults.faults.empty())
    std::fprintf(stderr, "armtrack emulate: link faults: %s\n",
                 sim::summary(st.link_faults).c_str());
  if (!o.truth.empty()) {
    write_truth(o.truth, truth);
    std::fprintf(stderr, "armtrack emulate: wrote %zu frames to %s\n", truth.size(),
                 o.truth.c_str());
  }
  return 0;
}

const Registration reg{
    "emulate", "Run the emulated sensor board on a pseudo-terminal (prints its path)",
    [](CLI::App& sub) {
      auto board = std::make_shared<BoardOptions>();
      board->mode = "ascii";  // the board's power-up default: readable in a terminal
      auto o = std::make_shared<EmulateOptions>();
      add_board_options(sub, board);
      sub.add_option("--seconds", o->seconds, "Stop after this many seconds (default: Ctrl-C)");
      sub.add_option("--scenario", o->scenario,
                     "Motion + sensor-error scenario of sim/ (see `armtrack simulate --help`); "
                     "default: clean built-in rotation");
      sub.add_option("--seed", o->seed, "Seed of the scenario's random draws")
          ->capture_default_str();
      sub.add_flag("--streaming", o->streaming, "Stream from power-up (no 'start' needed)");
      sub.add_flag("--no-rn41", o->no_rn41, "No RN-41 in between (a plain serial cable)");
      sub.add_flag("--rn41-disconnected", o->disconnected,
                   "The RN-41 link starts down (the PC must connect with $$$, C, ---)");
      sub.add_option("--baud", o->baud,
                     "The device's baud rate; a port opened at another rate sees garbage "
                     "(0 = accept any)")
          ->capture_default_str();
      sub.add_option("--drop-link-after", o->drop_link_after,
                     "Fault injection: drop the radio link after S seconds");
      sub.add_option("--stall-after", o->stall_after,
                     "Fault injection: the board stops responding after S seconds");
      sub.add_option("--fault", o->faults,
                     "Fault injection on the link, repeatable: garbage-bursts, drop-bytes, "
                     "stall, disconnect (the radio link; needs the RN-41), baud-mismatch "
                     "(a window of garbled bytes); each every --fault-every s");
      sub.add_option("--fault-every", o->link.every_s, "Period of each --fault, s")
          ->capture_default_str();
      sub.add_option("--fault-start", o->link.start_s, "No --fault before this time, s")
          ->capture_default_str();
      sub.add_option("--fault-garbage-bytes", o->link.garbage_bytes, "Largest garbage burst, bytes")
          ->capture_default_str();
      sub.add_option("--fault-drop-bytes", o->link.drop_bytes, "Largest run of dropped bytes")
          ->capture_default_str();
      sub.add_option("--fault-stall", o->link.stall_s,
                     "A stall: the board sends nothing for this long, s, then what it held")
          ->capture_default_str();
      sub.add_option("--fault-mismatch", o->link.mismatch_s,
                     "A baud mismatch: bytes garbled for this long, s")
          ->capture_default_str();
      sub.add_option("--fault-seed", o->link.seed, "Seed of the faults' positions and bytes")
          ->capture_default_str();
      sub.add_option("--truth", o->truth,
                     "Write every frame the board sent as CSV (t,gx..az,temp,cable_mm,counter,"
                     "sensor,status; SI) when stopping");
      return [board, o] { return run_emulate(*board, *o); };
    }};

}  // namespace
}  // namespace armtrack::app
