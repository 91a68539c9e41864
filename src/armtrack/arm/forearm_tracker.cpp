#include "armtrack/arm/forearm_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include "armtrack/arm/hook_opening.hpp"
#include "armtrack/arm/joint_angles.hpp"
#include "armtrack/arm/rest_detector.hpp"
#include "armtrack/arm/start_calibration.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/fusion/armtrack_filter.hpp"

namespace armtrack::arm {
namespace {

/// Half-width of the centred derivative of the gyro (the angular acceleration of the forearm
/// about the pivot), samples.
constexpr int kAlphaHalf = 3;

/// The orientation filter's parameters: the project's `armtrack` filter for this sensor's noise;
/// rests are the tracker's (centred detector, bias update, orientation held), not the filter's.
fusion::VqfParams filter_params(const ArmConfig& c, const ArmTrackerParams& p) {
  fusion::VqfParams v = fusion::with_sensor_noise(fusion::armtrack_params(),
                                                  {p.ekf.gyro_noise, p.ekf.acc_noise}, c.rate_hz);
  v.rest_bias_est = false;
  return v;
}

}  // namespace

Quat table_top_upper_arm(const Vec3& pivot, const Quat& forearm, const Quat& previous) {
  const Vec3 z = -pivot.normalized();
  Vec3 x = z.cross(forearm * Vec3::UnitZ());
  if (x.norm() < 1e-6) return previous;
  x.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Quat(r).normalized();
}

struct ForearmTracker::Impl {
  Impl(const ArmConfig& c, const ArmTrackerParams& p)
      : config(c),
        params(p),
        pivot(c.elbow_pivot()),
        calibrator(c, p),
        rest(tracking_rest_params(p), c.rate_hz),
        // Half a rest window (as ArmTracker): the rest flag of the sample fed is centred on it.
        delay(std::max<std::size_t>(
            kAlphaHalf, static_cast<std::size_t>(std::round(0.5 * p.rest_window_s * c.rate_hz)))),
        hook(HookOpeningParams{.hook_per_cable = c.hook_per_cable}, c.rate_hz) {
    if (c.start != "table-top") {
      throw InputError("arm.json: start: a forearm-only board (table-top mode) uses the "
                       "'table-top' start protocol, not '" +
                       c.start + "'");
    }
    reset_pose();
  }

  void reset_pose() {
    pose = ArmPose{};
    pose.mode = TrackingMode::kTableTop;
    // Before calibration: the start pose (forearm on the table, pointing forward).
    pose.forearm = quat_from_rotvec(Vec3(units::kPi / 2.0, 0, 0));
    pose.upper_arm = table_top_upper_arm(pivot, pose.forearm, Quat::Identity());
    pose.elbow = pivot;
    pose.hook = pivot + pose.forearm * Vec3(0, 0, -config.forearm.length_m);
    pose.joints = unobserved_nan(joint_angles(pose.upper_arm, pose.forearm));
  }

  static JointAngles unobserved_nan(JointAngles j) {
    j.shoulder_plane = j.shoulder_elevation = j.shoulder_rotation = kNaN;
    j.elbow_carrying = kNaN;
    return j;
  }

  void start_tracking() {
    const CalibrationResult& r = calibrator.result();
    mounting = Quat(r.forearm_mounting).normalized();
    bias0 = r.forearm_gyro_bias;
    rest_bias = Vec3::Zero();
    rest_bias_var = params.gyro_bias_init * params.gyro_bias_init;
    // The sensor's lever from the pivot, sensor frame.
    lever = r.forearm_mounting.transpose() * config.forearm.sensor_position_m;
    filter.emplace(filter_params(config, params), config.rate_hz);
    delayed.clear();
    rest.reset();
    align = Quat::Identity();
    const auto& buf = calibrator.buffer();
    std::size_t i = calibrator.still_begin();
    for (; i < calibrator.still_end(); ++i) step(buf[i]);
    // Body heading: the forearm pointed straight forward (body y) in the still start pose.
    const Vec3 z = filter->quat() * mounting.conjugate() * Vec3::UnitZ();
    align = quat_about_z(-units::kPi / 2.0 - std::atan2(z.y(), z.x()));
    for (; i < buf.size(); ++i) step(buf[i]);
    calibration = r;
    calibration.t_end = pose.t;
  }

  /// Feeds the filter half a rest window behind (so a sample is rest only when the samples on
  /// both sides of it are quiet), with the accelerometer less the acceleration of the sensor
  /// about the fixed pivot (α × r + ω × (ω × r)), α a centred derivative of the gyro. At rest the
  /// gyro bias is re-estimated (a Kalman average of the rate) and the orientation is held.
  void step(const OneImuSample& s) {
    const OneImuSample c{s.gyr - bias0, s.acc};
    const bool quiet = rest.update(c.gyr - rest_bias - filter->gyro_bias(), c.acc);
    pose.at_rest = quiet;
    delayed.push_back(c);
    if (delayed.size() <= delay) return;
    const std::size_t i0 = delayed.size() - 1 - delay;
    Vec3 num = Vec3::Zero();
    double den = 0.0;
    for (int j = -kAlphaHalf; j <= kAlphaHalf; ++j) {
      const long idx = static_cast<long>(i0) + j;
      if (idx < 0) continue;
      num += j * delayed[static_cast<std::size_t>(idx)].gyr;
      den += j * j;
    }
    const Vec3 alpha = num * config.rate_hz / den;
    const Vec3 w = delayed[i0].gyr - rest_bias - filter->gyro_bias();
    const Vec3 kinematic = alpha.cross(lever) + w.cross(w.cross(lever));
    const double dt = 1.0 / config.rate_hz;
    rest_bias_var += params.ekf.gyro_bias_walk * params.ekf.gyro_bias_walk * dt;
    if (quiet) {
      const double noise = params.ekf.gyro_noise * params.ekf.gyro_noise * config.rate_hz;
      const double k = rest_bias_var / (rest_bias_var + noise);
      rest_bias += k * w;
      rest_bias_var *= 1.0 - k;
      // Held: the filter turns by exactly nothing (its own bias in, zero rate out).
      filter->update(filter->gyro_bias(), delayed[i0].acc - kinematic, nullptr);
    } else {
      // The filter integrates one rate per sample interval: the mean of its two ends (the
      // device samples the rate; the last sample alone would put the orientation half a sample
      // late).
      const Vec3 mean = i0 > 0 ? Vec3(0.5 * (delayed[i0 - 1].gyr + delayed[i0].gyr))
                               : delayed[i0].gyr;
      filter->update(mean - rest_bias, delayed[i0].acc - kinematic, nullptr);
    }
    fed_gyr = delayed[i0].gyr;
    while (delayed.size() > delay + kAlphaHalf) delayed.pop_front();
  }

  /// Sensor → body at the newest sample: the filter's orientation turned forward through the
  /// samples it has not processed yet by their (bias-corrected) gyro.
  Quat predicted_sensor() const {
    Quat q = filter->quat();
    const double dt = 1.0 / config.rate_hz;
    const std::size_t pending = delayed.size() > delay ? delay : 0;
    const std::size_t first = delayed.size() - pending;
    const Vec3 b = rest_bias + filter->gyro_bias();
    for (std::size_t i = first; i < delayed.size(); ++i) {
      const Vec3 prev = i == first ? fed_gyr : delayed[i - 1].gyr;
      q = (q * quat_from_rotvec((0.5 * (prev + delayed[i].gyr) - b) * dt)).normalized();
    }
    return (align * q).normalized();
  }

  const ArmPose& update(const ImuSample& fa, double cable_mm) {
    ImuSample c = fa;
    calib::apply(config.forearm_sensor, c);
    const OneImuSample s{c.gyr, c.acc};
    pose.t = fa.t;
    if (!std::isfinite(cable_mm)) cable_mm = fa.cable_mm;
    pose.hook_open_mm = hook.update(cable_mm);

    if (!calibrate_or_step(
            calibrator, s, pose, [&] { start_tracking(); },
            [&](const OneImuSample& x) { step(x); }))
      return pose;
    pose.forearm = (predicted_sensor() * mounting.conjugate()).normalized();
    pose.upper_arm = table_top_upper_arm(pivot, pose.forearm, pose.upper_arm);
    pose.elbow = pivot;
    pose.hook = pivot + pose.forearm * Vec3(0, 0, -config.forearm.length_m);
    pose.joints = unobserved_nan(joint_angles(pose.upper_arm, pose.forearm));
    return pose;
  }

  ArmConfig config;
  ArmTrackerParams params;
  Vec3 pivot;
  TableTopCalibrator calibrator;
  RestDetector rest;
  std::size_t delay;  // samples the filter runs behind the newest
  HookOpening hook;
  std::optional<fusion::Vqf> filter;
  std::deque<OneImuSample> delayed;  // the last delay + kAlphaHalf samples (bias0 removed)
  Vec3 rest_bias = Vec3::Zero();     // bias learnt at the rests since the start, rad/s
  double rest_bias_var = 0.0;        // its variance per axis, (rad/s)²
  Vec3 fed_gyr = Vec3::Zero();
  Quat mounting = Quat::Identity();  // sensor → forearm segment
  Quat align = Quat::Identity();     // the filter's earth frame → body (about z)
  Vec3 bias0 = Vec3::Zero();
  Vec3 lever = Vec3::Zero();
  ArmPose pose;
  CalibrationResult calibration;
};

ForearmTracker::ForearmTracker(const ArmConfig& config, const ArmTrackerParams& params)
    : impl_(std::make_unique<Impl>(config, params)) {}
ForearmTracker::~ForearmTracker() = default;
ForearmTracker::ForearmTracker(ForearmTracker&&) noexcept = default;
ForearmTracker& ForearmTracker::operator=(ForearmTracker&&) noexcept = default;

const ArmPose& ForearmTracker::update(const ImuSample& forearm, double cable_mm) {
  return impl_->update(forearm, cable_mm);
}
const ArmPose& ForearmTracker::pose() const {
  return impl_->pose;
}
const CalibrationResult& ForearmTracker::calibration() const {
  return impl_->calibration;
}
Vec3 ForearmTracker::gyro_bias() const {
  return impl_->bias0 + impl_->rest_bias +
         (impl_->filter ? impl_->filter->gyro_bias() : Vec3::Zero());
}
void ForearmTracker::reset() {
  const ArmConfig c = impl_->config;
  const ArmTrackerParams p = impl_->params;
  impl_ = std::make_unique<Impl>(c, p);
}

}  // namespace armtrack::arm
