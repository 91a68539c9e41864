// The arm tracker on a two-IMU recording: hook-tip position (body frame, cm) and hook opening once
// a second, after the start protocol has calibrated the sensors. Usage: arm_from_recording rec.csv arm.json
#include <cmath>
#include <cstdio>
#include <exception>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/io/imu_csv.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s rec.csv arm.json\n", argv[0]);
    return 2;
  }
  try {
    const auto table = armtrack::io::read_csv(argv[1]);
    const auto upper = armtrack::io::imu_from_table(table, "upper_arm");
    const auto fore = armtrack::io::imu_from_table(table, "forearm");
    armtrack::arm::ArmTracker tracker(armtrack::arm::read_arm_config(argv[2]));
    const auto step = static_cast<std::size_t>(std::lround(fore.rate_hz));
    for (std::size_t i = 0; i < fore.samples.size() && i < upper.samples.size(); ++i) {
      const auto& p = tracker.update(upper.samples[i], fore.samples[i], fore.samples[i].cable_mm);
      if (p.calibration != armtrack::arm::CalibrationState::kTracking || i % step != 0) continue;
      std::printf("t %6.1f s  hook (%6.1f, %6.1f, %6.1f) cm  open %4.1f mm\n", p.t,
                  100 * p.hook.x(), 100 * p.hook.y(), 100 * p.hook.z(), p.hook_open_mm);
    }
    if (!tracker.calibration().done) std::fprintf(stderr, "start protocol not found\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arm_from_recording: %s\n", e.what());
    return 1;
  }
  return 0;
}
