// Link faults between the emulated board and the acquisition (issue 15, item 4): for each
// fault of sim/link_faults.hpp (and all at once) the board runs on its pty with that fault
// every P seconds while io::Acquisition records; the board's frame observer is the truth.
// Checks: no recorded sample that the board did not send, none twice, the frames lost between
// recorded ones = the decoder's lost-frame count (the counts add up), and every intact frame
// kept (lost ones were touched by a fault or never on the wire). Exit 1 if a check fails.
// Figures: bench/README.md, 'Faults'.
//
// Usage: bench_link_faults [SECONDS (default 60)] [PERIOD_S (default 10)] [FAULT...]
//        FAULT: garbage-bursts drop-bytes stall disconnect baud-mismatch all (default: each
//        alone, then all)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "armtrack/io/acquisition.hpp"
#include "armtrack/sim/clean_motion_source.hpp"
#include "armtrack/sim/link_faults.hpp"
#include "armtrack/sim/virtual_device.hpp"

namespace {

using namespace armtrack;

bool run(const std::string& name, const std::vector<sim::LinkFault>& faults, double seconds,
         double period) {
  sim::CleanMotionParams mp;
  mp.imu_count = 2;
  sim::CleanMotionSource source(mp);
  sim::VirtualDeviceSettings vs;
  vs.link_faults.faults = faults;
  vs.link_faults.every_s = period;
  vs.link_faults.keep_frame_sets = true;
  sim::VirtualDevice dev(source, vs);
  std::mutex mutex;
  std::vector<std::pair<protocol::RawFrame, protocol::DeviceConfig>> sent;
  dev.on_frame([&](const protocol::RawFrame& f, const firmware::FirmwareSettings& s) {
    protocol::DeviceConfig c;
    c.gyro_range = s.gyro_range;
    c.sample_period_us = s.sample_period_us;
    std::lock_guard lock(mutex);
    sent.emplace_back(f, c);
  });
  std::vector<protocol::RawFrame> dropped;
  dev.on_dropped([&](const protocol::RawFrame& f, const firmware::FirmwareSettings&) {
    std::lock_guard lock(mutex);
    dropped.push_back(f);
  });
  dev.start();
  io::AcquisitionSettings as;
  as.port = dev.slave_path();
  as.imu_count = 2;
  as.max_reconnects = -1;
  io::Acquisition acq(as);
  std::vector<ImuSample> recorded;
  acq.on_sample([&](const ImuSample& s) {
    std::lock_guard lock(mutex);
    recorded.push_back(s);
  });
  acq.start();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  acq.stop();
  dev.stop();
  const auto st = acq.stats();
  const auto fs = dev.stats().link_faults;
  const auto l = sim::reconcile(sent, recorded, dev.link_faults(), dropped);
  const bool adds_up = l.lost_between + l.dropped_on_board + l.not_streamed == st.lost_frames &&
                       l.not_sent == 0 && l.duplicates == 0;
  const bool intact_kept = l.intact_lost == 0;
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf(
      "%-15s sent %6llu = recorded %6llu + lost between %5llu (+ %llu dropped on the board + %llu "
      "not streamed = decoder: %5llu) + at the ends %3llu; off the wire %llu, intact lost %llu | "
      "%s | crc %llu, resyncs %llu, reconnects %u | %s%s\n",
      name.c_str(), u(l.sent), u(l.recorded), u(l.lost_between), u(l.dropped_on_board),
      u(l.not_streamed), u(st.lost_frames),
      u(l.lost_at_edges), u(l.lost_off_wire), u(l.intact_lost), sim::summary(fs).c_str(),
      u(st.crc_errors), u(st.resyncs), st.reconnects,
      adds_up ? "counts add up" : "COUNTS DO NOT ADD UP",
      intact_kept ? ", every intact frame kept" : ", INTACT FRAMES LOST");
  if (l.not_sent || l.duplicates)
    std::printf("  %llu recorded samples the board never sent, %llu twice\n", u(l.not_sent),
                u(l.duplicates));
  std::fflush(stdout);
  return adds_up && intact_kept;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const double seconds = argc > 1 ? std::stod(argv[1]) : 60.0;
    const double period = argc > 2 ? std::stod(argv[2]) : 10.0;
    std::vector<std::string> names;
    for (int i = 3; i < argc; ++i) names.emplace_back(argv[i]);
    if (names.empty())
      names = {"garbage-bursts", "drop-bytes", "stall", "disconnect", "baud-mismatch", "all"};
    bool ok = true;
    for (const auto& n : names) {
      std::vector<sim::LinkFault> f;
      if (n == "all")
        f = {sim::LinkFault::kGarbageBursts, sim::LinkFault::kDropBytes, sim::LinkFault::kStall,
             sim::LinkFault::kDisconnect, sim::LinkFault::kBaudMismatch};
      else
        f = {sim::parse_link_fault(n)};
      ok = run(n, f, seconds, period) && ok;
    }
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_link_faults: %s\n", e.what());
    return 2;
  }
}
