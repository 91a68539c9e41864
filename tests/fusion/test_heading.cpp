// The adaptive heading correction of armtrack's filter (heading_kf.hpp, docs/orientation.md): a
// constant heading offset converges, a sub-threshold field disturbance pulls the heading less than
// with the fixed-gain correction, the magnetometer delay is learned, and a motion-induced heading
// drift is learned by the drift-rate state.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "armtrack/core/units.hpp"
#include "armtrack/fusion/armtrack_filter.hpp"
#include "fusion/fusion_testing.hpp"

namespace armtrack::fusion {
namespace {

using fusion_test::about;
using fusion_test::kGravityUp;
using fusion_test::kRate;
using units::deg_to_rad;
using units::rad_to_deg;
const Vec3 kField(0.0, 20.0, -40.0);  // µT, north and dipping down (ENU)

/// Continuous motion (never at rest): heading swinging ±60° plus a slow turn, small tilts; starts
/// with a heading of 50° that a 6-D filter cannot know.
Quat motion(double t) {
  return about(Vec3::UnitZ(), deg_to_rad(50.0) + 1.0 * std::sin(0.6 * t) + 0.05 * t) *
         about(Vec3::UnitX(), 0.3 * std::sin(0.9 * t)) *
         about(Vec3::UnitY(), 0.2 * std::cos(0.7 * t));
}

struct HeadingRun {
  double max_heading_err_deg = 0;  ///< over [t_from, end]
  double final_heading_err_deg = 0;
};

/// Feeds the motion for `seconds`; `field(t)` is the earth-frame field (µT), `gyr_err(t)` an extra
/// sensor-frame rate (rad/s), `delay` samples of magnetometer delay.
template <class Field, class GyrErr>
HeadingRun run(Vqf& f, double seconds, Field field, GyrErr gyr_err, int delay = 0,
               double t_from = 0, double rate = kRate) {
  HeadingRun out;
  std::deque<Vec3> mags;
  const auto n = static_cast<int>(seconds * rate);
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    const Quat q0 = motion(t - 1.0 / rate), q1 = motion(t);
    const Vec3 gyr = rotvec_from_quat(q0.conjugate() * q1) * rate + gyr_err(t);
    mags.push_back(q1.conjugate() * field(t));
    if (int(mags.size()) > delay + 1) mags.pop_front();
    f.update(gyr, q1.conjugate() * kGravityUp, &mags.front());
    const double e = std::abs(rad_to_deg(heading_error_signed(f.quat(), q1)));
    if (t >= t_from) out.max_heading_err_deg = std::max(out.max_heading_err_deg, e);
    out.final_heading_err_deg = e;
  }
  return out;
}

const auto kNoGyrErr = [](double) { return Vec3::Zero(); };
const auto kConstField = [](double) { return kField; };

TEST(Heading, ConstantOffsetConvergesInUndisturbedField) {
  Vqf f(armtrack_params(), kRate);
  const HeadingRun r = run(f, 60.0, kConstField, kNoGyrErr, 0, 20.0);
  EXPECT_LT(r.max_heading_err_deg, 0.5);
  EXPECT_LT(r.final_heading_err_deg, 0.1);
  EXPECT_FALSE(f.mag_disturbed());
  EXPECT_LT(rad_to_deg(std::sqrt(f.heading_var())), 1.0);
}

/// Maximum heading pull of a 10-s field disturbance below the detection thresholds (norm +4 %,
/// dip −4°, direction turned by 14.6°) after 40 s in the undisturbed field.
double disturbance_pull_deg(const VqfParams& p) {
  Vqf f(p, kRate);
  const auto field = [](double t) {
    return (t >= 40.0 && t < 50.0) ? Vec3(kField + Vec3(6.0, 3.0, 0.0)) : kField;
  };
  return run(f, 50.0, field, kNoGyrErr, 0, 40.0).max_heading_err_deg;
}

TEST(Heading, GainTimeConstantDoesNotDependOnTheSampleRate) {
  // The field turns by 10° about the vertical at 30 s (norm and dip unchanged: not a detected
  // disturbance); the heading follows the magnetometer. Time for the remaining offset to fall to
  // 1/e at 50 Hz vs 400 Hz: equal with heading.mag_ref_rate_hz, √8 apart with per-sample variance.
  const double turn = deg_to_rad(10.0);
  const auto turned = [&](double t) {
    return t < 30.0 ? kField : Vec3(about(Vec3::UnitZ(), turn) * kField);
  };
  const auto t63 = [&](VqfParams p, double rate) {
    Vqf f(p, rate);
    run(f, 30.0, turned, kNoGyrErr, 0, 0, rate);
    // Continue sample by sample to find the crossing.
    const auto n = static_cast<int>(60.0 * rate);
    for (int i = static_cast<int>(30.0 * rate); i < n; ++i) {
      const double t = i / rate;
      const Quat q0 = motion(t - 1.0 / rate), q1 = motion(t);
      f.update(rotvec_from_quat(q0.conjugate() * q1) * rate, q1.conjugate() * kGravityUp,
               &static_cast<const Vec3&>(Vec3(q1.conjugate() * turned(t))));
      // The estimate moves from the truth towards the magnetometer's heading, 10° away from it:
      // the remaining offset is 10° − |estimate − truth|.
      const double off = 10.0 - std::abs(rad_to_deg(heading_error_signed(f.quat(), q1)));
      if (off < 10.0 / M_E) return t - 30.0;
    }
    return 1e9;
  };
  VqfParams scaled = armtrack_params();
  const double a = t63(scaled, 50.0), b = t63(scaled, 400.0);
  EXPECT_NEAR(a / b, 1.0, 0.25) << a << " s vs " << b << " s";
  EXPECT_GT(a, 1.0);
  EXPECT_LT(a, 30.0);
  VqfParams per_sample = scaled;
  per_sample.heading.mag_ref_rate_hz = 0;
  const double c = t63(per_sample, 50.0), d = t63(per_sample, 400.0);
  EXPECT_GT(c / d, 2.0) << c << " s vs " << d << " s";
}

TEST(Heading, SubThresholdDisturbancePullsLessThanFixedGain) {
  const double adaptive = disturbance_pull_deg(armtrack_params());
  VqfParams fixed = armtrack_params();
  fixed.heading.dist_gain = 0;  // the same filter without the disturbance evidence in R
  const double plain = disturbance_pull_deg(fixed);
  const double vqf = disturbance_pull_deg(vqf_params());
  EXPECT_LT(adaptive, 6.0);
  EXPECT_LT(adaptive, 0.7 * plain);
  EXPECT_LT(adaptive, 0.7 * vqf);
}

TEST(Heading, MagnetometerDelayIsLearned) {
  // 4 samples at 200 Hz = 20 ms behind the gyro.
  Vqf f(armtrack_params(), kRate);
  const HeadingRun r = run(f, 120.0, kConstField, kNoGyrErr, 4, 60.0);
  EXPECT_NEAR(f.mag_delay(), 0.020, 0.004);
  VqfParams p = armtrack_params();
  p.mag_delay.estimate = false;
  Vqf g(p, kRate);
  const HeadingRun uncompensated = run(g, 120.0, kConstField, kNoGyrErr, 4, 60.0);
  EXPECT_LT(r.max_heading_err_deg, 0.5 * uncompensated.max_heading_err_deg);
}

TEST(Heading, MotionInducedDriftIsLearned) {
  // The optional drift-rate state (off in armtrack_params()). An extra 0.1 °/s about the (mostly
  // vertical) sensor z axis: the 6-D heading drifts, the drift-rate state learns part of it (its
  // prior, a Gauss–Markov process of σ ≈ 0.0045 °/s and τ = 10 s, is meant for BROAD's 0.01–0.05
  // °/s), so the 9-D heading lags less than with the 1-state filter (measured 0.77° vs 1.07°).
  const auto err = [](double) { return Vec3(0.0, 0.0, deg_to_rad(0.1)); };
  VqfParams p = armtrack_params();
  p.rest_bias_est = p.motion_bias_est = false;  // the bias estimator would otherwise take it
  p.mag_delay.estimate = false;
  p.heading.rw_dps = 0.02;
  p.heading.drift_rw = 0.002;  // off in armtrack_params()
  p.heading.drift_tau = 10.0;
  Vqf f(p, kRate);
  const HeadingRun with_drift = run(f, 120.0, kConstField, err, 0, 60.0);
  EXPECT_GT(rad_to_deg(f.heading_drift()), 0.01);
  EXPECT_LT(rad_to_deg(f.heading_drift()), 0.1);
  p.heading.drift_rw = 0;
  Vqf g(p, kRate);
  const HeadingRun without = run(g, 120.0, kConstField, err, 0, 60.0);
  EXPECT_LT(with_drift.max_heading_err_deg, 0.8 * without.max_heading_err_deg);
}

}  // namespace
}  // namespace armtrack::fusion
