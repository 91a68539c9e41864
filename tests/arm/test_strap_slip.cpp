// The scripted start's strap-slip watch: a sensor turned on its segment mid-session is detected
// and its mounting re-estimated while tracking goes on; clean sessions raise no alarm.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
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
  double t_calibrated = -1;      ///< end of the start protocol, s
  double detected = -1;          ///< first sample after the slip with slips() > 0, s
  int slips = 0;                 ///< at the end of the session
  std::vector<double> hook_rms;  ///< hook-tip RMS per 10 s after the slip (or calibration), m
  double before_slip_rms = 0;    ///< hook-tip RMS from calibration to the slip, m
  double min_confidence = 1;     ///< lowest calibration_confidence after the slip
  double peak_ratio = 0;         ///< the watch's highest window / limit
};

/// A `rehab-session` with the thesis' error model; from t_slip (seconds after calibration; < 0:
/// never) the samples of sensor `segment` are those of a sensor turned by `slip` on its segment.
/// knock_every_s > 0: instead, every so often while tracking, a knock on that sensor (50 ms of
/// 40 m/s² across it).
SlipRun run(std::uint64_t seed, int blocks, int segment, const Quat& slip, double t_slip,
            const ArmTrackerParams& params = {}, double knock_every_s = 0) {
  sim::ScenarioOptions o;
  o.seed = seed;
  sim::ArmSessionParams p;
  p.blocks = blocks;
  auto sc = sim::make_arm_session_scenario(p, o);
  ArmTracker tracker(simulate::arm_config_of(*sc.scenario->arm_description()), params);
  sim::BoardSource& src = sc.scenario->source();
  SlipRun out;
  double sum = 0, n = 0, before = 0, nb = 0, bin_end = 0;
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
    if (knock_every_s > 0 && out.t_calibrated >= 0 &&
        std::fmod(t - out.t_calibrated, knock_every_s) > knock_every_s - 0.05)
      x[segment].acc.x() += 40.0;
    const ArmPose& pose = tracker.update(x[0], x[1], r.cable_mm);
    if (pose.calibration != CalibrationState::kTracking) continue;
    if (out.t_calibrated < 0) {
      out.t_calibrated = t;
      bin_end = t + (t_slip >= 0 ? t_slip : 0) + 10;
    }
    const double e2 = (pose.hook - sc.session->truth(t).hook).squaredNorm();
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
  out.peak_ratio = tracker.slip_monitor().peak_ratio();
  return out;
}

/// Hook-tip RMS over the bins from 10 s after the slip on (the first bin holds the detection).
double after_first_bin(const SlipRun& r, double* worst) {
  double sum = 0;
  *worst = 0;
  // A run that never calibrated, or stopped at the first bin, has nothing to score: NaN fails
  // every bound below.
  if (r.hook_rms.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 1; i < r.hook_rms.size(); ++i) {
    sum += r.hook_rms[i] * r.hook_rms[i];
    *worst = std::max(*worst, r.hook_rms[i]);
  }
  return std::sqrt(sum / static_cast<double>(r.hook_rms.size() - 1));
}

void expect_recovery(int segment, double deg, const Vec3& axis) {
  const Quat slip = quat_from_rotvec(deg_to_rad(deg) * axis.normalized());
  for (std::uint64_t seed : {1u, 2u}) {
    const SlipRun r = run(seed, 2, segment, slip, 30.0);
    ASSERT_GT(r.t_calibrated, 0);
    ASSERT_EQ(r.slips, 1) << "seed " << seed;
    EXPECT_LT(r.detected - (r.t_calibrated + 30.0), 3.0) << "seed " << seed;
    EXPECT_LT(r.min_confidence, 0.5) << "seed " << seed;
    ASSERT_GE(r.hook_rms.size(), 6u);
    double worst = 0;
    const double rms = after_first_bin(r, &worst);
    EXPECT_LT(rms, 0.015) << "seed " << seed;
    EXPECT_LT(worst, 0.025) << "seed " << seed;
    // Without the watch the slipped mounting stays: the hook tip is off by decimetres.
    ArmTrackerParams off;
    off.slip.enabled = false;
    const SlipRun w = run(seed, 2, segment, slip, 30.0, off);
    double ignored = 0;
    EXPECT_EQ(w.slips, 0);
    EXPECT_GT(after_first_bin(w, &ignored), 5 * rms) << "seed " << seed;
  }
}

TEST(StrapSlip, ForearmSensorSlipIsDetectedAndTheHookTipRecovers) {
  // 35° about an axis mostly along the forearm (a strap turning round it), as the free-motion test.
  expect_recovery(TwoSegmentEkf::kForearm, 35.0, Vec3(0.3, -0.4, 1.0));
}

TEST(StrapSlip, UpperArmSensorSlipIsDetectedAndTheHookTipRecovers) {
  expect_recovery(TwoSegmentEkf::kUpperArm, 30.0, Vec3(0.5, 0.3, 1.0));
}

TEST(StrapSlip, CleanSessionsRaiseNoAlarm) {
  for (std::uint64_t seed = 101; seed <= 104; ++seed) {
    const SlipRun r = run(seed, 4, 0, Quat::Identity(), -1);
    ASSERT_GT(r.t_calibrated, 0) << "seed " << seed;  // a tracker that never calibrates: no alarm
    ASSERT_GE(r.hook_rms.size(), 2u) << "seed " << seed;
    EXPECT_EQ(r.slips, 0) << "seed " << seed;
    EXPECT_DOUBLE_EQ(r.min_confidence, 1.0) << "seed " << seed;
    // The margin: the statistic stays well under its limit.
    EXPECT_LT(r.peak_ratio, 0.6) << "seed " << seed;
  }
}

TEST(StrapSlip, KnocksOnASensorAreNotASlip) {
  for (int segment : {TwoSegmentEkf::kUpperArm, TwoSegmentEkf::kForearm}) {
    const SlipRun r = run(1, 2, segment, Quat::Identity(), -1, {}, 7.0);
    ASSERT_GT(r.t_calibrated, 0) << "segment " << segment;
    EXPECT_EQ(r.slips, 0) << "segment " << segment;
    double worst = 0;
    EXPECT_LT(after_first_bin(r, &worst), 0.015) << "segment " << segment;
  }
}

TEST(StrapSlipMonitor, AJumpOfTheInnovationsIsASlipWithItsOnsetNoiseIsNot) {
  constexpr double kRate = 100.0;
  StrapSlipMonitor m(StrapSlipParams{}, kRate);
  std::mt19937_64 rng(7);
  std::chi_squared_distribution<double> chi2(3.0);
  TwoSegmentEkf::Innovation nis;
  const long jump = 60 * 100;
  int slipped = -1;
  long at = -1;
  for (long k = 0; k < 90 * 100 && slipped < 0; ++k) {
    nis.acc = {chi2(rng), chi2(rng)};
    if (k >= jump) nis.acc[1] += 60.0;  // the forearm's accelerometer no longer fits
    slipped = m.update(nis, true);
    at = k;
  }
  ASSERT_EQ(slipped, TwoSegmentEkf::kForearm);
  EXPECT_EQ(m.slips(), 1);
  EXPECT_LT(static_cast<double>(at - jump) / kRate, 1.5);
  EXPECT_NEAR(static_cast<double>(m.onset()), static_cast<double>(jump), 5.0);
  EXPECT_DOUBLE_EQ(m.settled(), 0.0);
  // χ² noise alone, 10 minutes (and twice its level on both: a harder but consistent motion).
  StrapSlipMonitor quiet(StrapSlipParams{}, kRate);
  for (long k = 0; k < 600 * 100; ++k) {
    const double f = k > 300 * 100 ? 2.0 : 1.0;
    nis.acc = {f * chi2(rng), f * chi2(rng)};
    ASSERT_LT(quiet.update(nis, true), 0) << "at " << k;
  }
  EXPECT_EQ(quiet.slips(), 0);
  // A knock: 0.1 s of huge innovations on one sensor, every 10 s.
  for (long k = 0; k < 120 * 100; ++k) {
    nis.acc = {chi2(rng), chi2(rng)};
    if (k % 1000 < 10) nis.acc[0] = 5000.0;
    ASSERT_LT(quiet.update(nis, true), 0) << "knock at " << k;
  }
}

}  // namespace
}  // namespace armtrack::arm
