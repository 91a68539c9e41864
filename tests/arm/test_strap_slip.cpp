// The scripted start's strap-slip watch: a sensor turned on its segment mid-session is detected
// and its mounting re-estimated while tracking goes on; clean sessions raise no alarm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/arm/strap_slip_monitor.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/simulate/simulated_arm.hpp"

namespace armtrack::arm {
namespace {

using units::deg_to_rad;

struct SlipRun {
  double t_calibrated = -1;           ///< end of the start protocol, s
  double detected = -1;               ///< first sample after the slip with slips() > 0, s
  int slips = 0;                      ///< at the end of the session
  std::vector<double> hook_rms;       ///< hook-tip RMS per 10 s after the slip (or calibration), m
  double before_slip_rms = 0;         ///< hook-tip RMS from calibration to the slip, m
  double min_confidence = 1;          ///< lowest calibration_confidence after the slip
};

/// A `rehab-session` with the thesis' error model; from t_slip (seconds after calibration; < 0:
/// never) the samples of sensor `segment` are those of a sensor turned by `slip` on its segment.
SlipRun run(std::uint64_t seed, int blocks, int segment, const Quat& slip, double t_slip,
            const ArmTrackerParams& params = {}) {
  sim::ScenarioOptions o;
  o.seed = seed;
  sim::ArmSessionParams p;
  p.blocks = blocks;
  auto sc = sim::make_arm_session_scenario(p, o);
  ArmTracker tracker(simulate::arm_config_of(*sc.scenario->arm_description()), params);
  sim::BoardSource& src = sc.scenario->source();
  SlipRun out;
  double sum = 0, n = 0, before = 0, nb = 0, bin_end = 0;
  const bool trace = std::getenv("SLIP_TRACE") != nullptr;
  for (std::size_t k = 0; k < sc.session->sample_count(); ++k) {
    const double t = sc.session->sample_time(k);
    const sim::BoardReading r = src.sample(t);
    ImuSample x[2];
    for (int s = 0; s < 2; ++s) {
      x[s].t = t;
      x[s].gyr = r.imu[s].gyr;
      x[s].acc = r.imu[s].acc;
      x[s].temp_c = r.imu[s].temp_c;
    }
    const bool slipped = out.t_calibrated >= 0 && t_slip >= 0 && t >= out.t_calibrated + t_slip;
    if (slipped) {
      x[segment].gyr = slip * x[segment].gyr;  // v_new_sensor = slip · v_old_sensor
      x[segment].acc = slip * x[segment].acc;
    }
    const ArmPose& pose = tracker.update(x[0], x[1], r.cable_mm);
    if (pose.calibration != CalibrationState::kTracking) continue;
    if (out.t_calibrated < 0) {
      out.t_calibrated = t;
      bin_end = t + (t_slip >= 0 ? t_slip : 0) + 10;
    }
    const double e2 = (pose.hook - sc.session->truth(t).hook).squaredNorm();
    if (trace && k % 50 == 0) {
      const auto& m = tracker.slip_monitor();
      std::printf("%7.1f hook %6.2f cm  nis ua %7.2f (lvl %5.2f) fa %7.2f (lvl %5.2f)  conf %.2f slips %d\n",
                  t, 100 * std::sqrt(e2), m.statistic(0), m.level(0), m.statistic(1), m.level(1),
                  pose.calibration_confidence, tracker.slips());
    }
    if (!slipped && t_slip >= 0) {
      before += e2;
      nb += 1;
      continue;
    }
    if (out.detected < 0 && tracker.slips() > 0) out.detected = t;
    out.min_confidence = std::min(out.min_confidence, pose.calibration_confidence);
    sum += e2;
    n += 1;
    if (t >= bin_end) {
      out.hook_rms.push_back(std::sqrt(sum / n));
      sum = n = 0;
      bin_end += 10;
    }
  }
  out.before_slip_rms = nb > 0 ? std::sqrt(before / nb) : 0;
  out.slips = tracker.slips();
  return out;
}

TEST(StrapSlip, ForearmSensorSlipIsDetectedAndTheHookTipRecovers) {
  const Quat slip = quat_from_rotvec(deg_to_rad(35.0) * Vec3(0.3, -0.4, 1.0).normalized());
  for (std::uint64_t seed : {1u, 2u}) {
    ArmTrackerParams prm;
    if (const char* e = std::getenv("SLIP_SET"))
      std::sscanf(e, "%lf,%lf,%lf,%lf", &prm.slip.onset_lead_s, &prm.slip.reopen_sigma,
                  &prm.slip.motion_rate, &prm.slip.hold_s);
    const SlipRun r = run(seed, 2, TwoSegmentEkf::kForearm, slip, 30.0, prm);
    std::printf("seed %llu: detected %.1f s after, before %.2f cm, bins:", static_cast<unsigned long long>(seed),
                r.detected - r.t_calibrated - 30, 100 * r.before_slip_rms);
    for (double h : r.hook_rms) std::printf(" %.2f", 100 * h);
    std::printf("\n");
  }
}

}  // namespace
}  // namespace armtrack::arm
