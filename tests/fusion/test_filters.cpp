// Orientation filters on analytic motions: known rotations, 90° pitch and beyond, saturation,
// the factory, and the offline smoother.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/fusion/armtrack_filter.hpp"
#include "armtrack/fusion/batch.hpp"
#include "armtrack/fusion/orientation_filter.hpp"
#include "fusion/fusion_testing.hpp"

namespace armtrack::fusion {
namespace {

using fusion_test::about;
using fusion_test::kGravityUp;
using fusion_test::kRate;
using units::deg_to_rad;
using units::rad_to_deg;

/// Noise-free IMU readings of a motion given as orientation over time (sensor → earth), with the
/// body rate from consecutive orientations and gravity as the only specific force.
struct Analytic {
  ImuSeries series;
  std::vector<Quat> truth;
};

template <class F>
Analytic analytic(F orientation, double seconds) {
  Analytic a;
  a.series.rate_hz = kRate;
  const auto n = static_cast<std::size_t>(seconds * kRate);
  for (std::size_t i = 0; i < n; ++i) {
    const Quat q0 = orientation((double(i) - 1.0) / kRate);
    const Quat q1 = orientation(double(i) / kRate);
    // Sample i brings the orientation from t_{i−1} to t_i: the rate over that interval.
    a.series.gyr.push_back(rotvec_from_quat(q0.conjugate() * q1) * kRate);
    a.series.acc.push_back(q1.conjugate() * kGravityUp);
    a.truth.push_back(q1);
  }
  return a;
}

double max_error_deg(const std::vector<Quat>& est, const std::vector<Quat>& truth) {
  double e = 0;
  for (std::size_t i = 0; i < est.size(); ++i)
    e = std::max(e, rotation_angle(est[i] * truth[i].conjugate()));
  return rad_to_deg(e);
}

TEST(Filters, FactoryKnowsEveryName) {
  for (const auto& name : filter_names()) {
    auto f = make_filter(name, kRate);
    ASSERT_NE(f, nullptr) << name;
    f->update(Vec3::Zero(), kGravityUp, nullptr);
    EXPECT_NEAR(f->quat().norm(), 1.0, 1e-9) << name;
  }
  EXPECT_EQ(filter_names().front(), "armtrack");
  EXPECT_THROW(make_filter("kalman9000", kRate), UsageError);
  EXPECT_THROW(make_filter("armtrack", 0.0), UsageError);
}

TEST(Filters, ConstantRateAboutVerticalIsIntegratedExactly) {
  // 2 s still, then 90 °/s about earth z for 4 s (gravity stays on the sensor's z axis).
  const auto a = analytic(
      [](double t) { return about(Vec3::UnitZ(), deg_to_rad(90.0) * std::max(0.0, t - 2.0)); },
      6.0);
  for (const auto& name : estimator_names()) {
    const auto r = estimate(name, a.series, false);
    EXPECT_LT(max_error_deg(r.quat, a.truth), 0.2) << name;
  }
}

TEST(Filters, PitchThroughNinetyAndBeyondHasNoGimbalLock) {
  // Still, then pitch 0 → 180° about y at 45 °/s, through the Euler singularity at 90°.
  const auto a = analytic(
      [](double t) {
        return about(Vec3::UnitY(), deg_to_rad(45.0) * std::clamp(t - 2.0, 0.0, 4.0));
      },
      8.0);
  for (const auto& name : {"armtrack", "vqf", "baseline", "armtrack-offline"}) {
    const auto r = estimate(name, a.series, false);
    EXPECT_LT(max_error_deg(r.quat, a.truth), 0.5) << name;
    // Exactly at 90°: sample at t = 4 s.
    EXPECT_LT(rad_to_deg(rotation_angle(r.quat[800] * a.truth[800].conjugate())), 0.5) << name;
  }
}

TEST(Filters, TiltedMultiAxisRotationIsTracked) {
  const Vec3 axis = Vec3(1.0, 1.0, 0.3).normalized();
  const auto a = analytic(
      [&](double t) {
        const double s = std::max(0.0, t - 2.0);
        return about(axis, deg_to_rad(60.0) * std::sin(0.8 * s)) * about(Vec3::UnitZ(), 0.3 * s);
      },
      20.0);
  for (const auto& name : {"armtrack", "vqf", "armtrack-offline"}) {
    const auto r = estimate(name, a.series, false);
    EXPECT_LT(max_error_deg(r.quat, a.truth), 1.0) << name;
  }
}

TEST(Filters, GyroBiasIsLearnedAtRest) {
  const Vec3 bias(deg_to_rad(0.5), deg_to_rad(-0.3), deg_to_rad(0.2));
  Vqf f(armtrack_params(), kRate);
  for (int i = 0; i < int(20 * kRate); ++i) f.update(bias, kGravityUp, nullptr);
  EXPECT_TRUE(f.at_rest());
  EXPECT_LT((f.gyro_bias() - bias).norm(), deg_to_rad(0.02));
  EXPECT_LT(rad_to_deg(rotation_angle(f.quat())), 0.5);
}

TEST(Filters, GyroSaturationIsFlagged) {
  VqfParams p = armtrack_params();
  p.gyr_range = deg_to_rad(300.0);
  Vqf f(p, kRate);
  f.update(Vec3(deg_to_rad(100.0), 0, 0), kGravityUp, nullptr);
  EXPECT_FALSE(f.gyro_saturated());
  f.update(Vec3(0, deg_to_rad(-300.0), 0), kGravityUp, nullptr);
  EXPECT_TRUE(f.gyro_saturated());
  f.update(Vec3::Zero(), kGravityUp, nullptr);
  EXPECT_FALSE(f.gyro_saturated());
}

TEST(Filters, HeadingFollowsMagnetometer) {
  // Sensor still, rotated 40° about z: the field (north, down-dipping) seen in the sensor frame.
  const Quat q = about(Vec3::UnitZ(), deg_to_rad(40.0));
  const Vec3 field_earth(0.0, 20.0, -40.0);
  ImuSeries s;
  s.rate_hz = kRate;
  for (int i = 0; i < int(60 * kRate); ++i) {
    s.gyr.push_back(Vec3::Zero());
    s.acc.push_back(q.conjugate() * kGravityUp);
    s.mag.push_back(q.conjugate() * field_earth);
  }
  for (const auto& name : {"armtrack", "vqf", "madgwick", "mahony", "armtrack-offline"}) {
    const auto r = estimate(name, s, true);
    EXPECT_LT(rad_to_deg(rotation_angle(r.quat.back() * q.conjugate())), 1.0) << name;
  }
}

}  // namespace
}  // namespace armtrack::fusion
