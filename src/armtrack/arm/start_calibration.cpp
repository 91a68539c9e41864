#include "armtrack/arm/start_calibration.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace armtrack::arm {
namespace {

RestDetectorParams still_params(const ArmTrackerParams& p) {
  // Before the N-pose the gyro bias is unknown (ADIS16350: up to ~1 °/s per power cycle), so the
  // still test tolerates a larger mean rate than the rest test of the calibrated tracker.
  RestDetectorParams r;
  r.window_s = p.rest_window_s;
  r.mean_rate = 0.1;
  r.peak_rate = 0.25;
  r.acc_std = p.rest_acc_threshold;
  return r;
}

}  // namespace

RestDetectorParams tracking_rest_params(const ArmTrackerParams& p) {
  RestDetectorParams r;
  r.window_s = p.rest_window_s;
  r.mean_rate = p.rest_gyro_threshold;
  r.acc_std = p.rest_acc_threshold;
  return r;
}

Vec3 principal_axis(const std::vector<Vec3>& rates, double* planarity) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const Vec3& w : rates) S += w * w.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
  if (planarity) {
    const double tr = S.trace();
    *planarity = tr > 0 ? es.eigenvalues()(2) / tr : 0.0;
  }
  return es.eigenvectors().col(2).normalized();
}

Eigen::Matrix3d mounting_from_axes(const Vec3& up_sensor, const Vec3& axis_sensor,
                                   const Eigen::Matrix3d& nominal) {
  const Vec3 z = up_sensor.normalized();
  Vec3 x = axis_sensor - axis_sensor.dot(z) * z;
  const Vec3 x_nominal = nominal.row(0).transpose();
  if (x.norm() < 0.3) x = x_nominal - x_nominal.dot(z) * z;
  x.normalize();
  if (x.dot(x_nominal) < 0) x = -x;
  const Vec3 y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  return r;
}

Eigen::Matrix3d table_top_mounting(const Vec3& up_sensor, const Vec3& hinge_sensor,
                                   const Eigen::Matrix3d& nominal) {
  const Vec3 y = up_sensor.normalized();
  Vec3 x = hinge_sensor - hinge_sensor.dot(y) * y;
  const Vec3 x_nominal = nominal.row(0).transpose();
  if (x.norm() < 0.3) x = x_nominal - x_nominal.dot(y) * y;
  x.normalize();
  if (x.dot(x_nominal) < 0) x = -x;
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = x.cross(y).transpose();
  return r;
}

StillRun::StillRun(const ArmTrackerParams& params, double rate_hz)
    : min_s_(params.still_npose_min_s),
      rate_hz_(rate_hz),
      window_(static_cast<std::size_t>(std::round(params.rest_window_s * rate_hz))) {}

bool StillRun::update(bool still, std::size_t idx, std::size_t& begin, std::size_t& end) {
  if (still && !in_run_) {
    in_run_ = true;
    run_begin_ = idx + 1 >= window_ ? idx + 1 - window_ : 0;
  } else if (!still && in_run_) {
    in_run_ = false;
    const std::size_t min_len = static_cast<std::size_t>(min_s_ * rate_hz_);
    if (idx - run_begin_ >= min_len) {
      // Trim the edges: the first samples of a movement sit inside the last window.
      begin = run_begin_ + static_cast<std::size_t>(0.2 * rate_hz_);
      end = idx > window_ ? idx - window_ : idx;
      return true;
    }
  }
  return false;
}

double StillRun::progress(std::size_t size) const {
  if (!in_run_) return 0.0;
  return std::min(1.0, static_cast<double>(size - run_begin_) / (min_s_ * rate_hz_));
}

StartProtocolCalibrator::StartProtocolCalibrator(const ArmConfig& config,
                                                 const ArmTrackerParams& params)
    : config_(config),
      params_(params),
      rate_hz_(config.rate_hz),
      still_{RestDetector(still_params(params), config.rate_hz),
             RestDetector(still_params(params), config.rate_hz)},
      rest_{RestDetector(tracking_rest_params(params), config.rate_hz),
            RestDetector(tracking_rest_params(params), config.rate_hz)},
      run_(params, config.rate_hz) {}

void StartProtocolCalibrator::reset() {
  for (auto& d : still_) d.reset();
  for (auto& d : rest_) d.reset();
  state_ = CalibrationState::kHoldStill;
  buf_.clear();
  run_.reset();
  elbow_rates_.clear();
  shoulder_rates_.clear();
  elbow_angle_ = shoulder_angle_ = 0.0;
  result_ = {};
}

double StartProtocolCalibrator::progress() const {
  switch (state_) {
    case CalibrationState::kHoldStill:
      return run_.progress(buf_.size());
    case CalibrationState::kElbowCycles:
      return std::min(1.0, elbow_angle_ / 9.0);  // 3 cycles × 2 × ~1.5 rad
    case CalibrationState::kShoulderCycles:
      return std::min(1.0, shoulder_angle_ / 5.0);  // 2 cycles × 2 × ~1.3 rad
    default:
      return 1.0;
  }
}

bool StartProtocolCalibrator::update(const TwoImuSample& s) {
  if (state_ == CalibrationState::kTracking) return false;
  buf_.push_back(s);
  const std::size_t idx = buf_.size() - 1;
  const double dt = 1.0 / rate_hz_;

  if (state_ == CalibrationState::kHoldStill) {
    const bool both = still_[0].update(s.gyr[0], s.acc[0]) & still_[1].update(s.gyr[1], s.acc[1]);
    if (run_.update(both, idx, still_begin_, still_end_)) {
      for (int k = 0; k < 2; ++k) {
        Vec3 sum = Vec3::Zero();
        for (std::size_t i = still_begin_; i < still_end_; ++i) sum += buf_[i].gyr[k];
        bias_[k] = sum / static_cast<double>(still_end_ - still_begin_);
      }
      state_ = CalibrationState::kElbowCycles;
    }
    return false;
  }

  const Vec3 wu = s.gyr[0] - bias_[0];
  const Vec3 wf = s.gyr[1] - bias_[1];
  const double nu = wu.norm(), nf = wf.norm();
  if (nf > 0.5 && nu < 0.35 * nf) {
    elbow_rates_.push_back(wf);
    elbow_angle_ += nf * dt;
  } else if (nu > 0.5) {
    shoulder_rates_.push_back(wu);
    shoulder_angle_ += nu * dt;
  }
  if (state_ == CalibrationState::kElbowCycles && shoulder_angle_ > 0.3)
    state_ = CalibrationState::kShoulderCycles;
  const bool rest_both = rest_[0].update(wu, s.acc[0]) & rest_[1].update(wf, s.acc[1]);
  if (state_ == CalibrationState::kShoulderCycles && shoulder_angle_ > 2.0 && elbow_angle_ > 3.0 &&
      rest_both &&
      std::min(rest_[0].rest_duration(), rest_[1].rest_duration()) >= params_.calibration_rest_s) {
    finish();
    return true;
  }
  return false;
}

void StartProtocolCalibrator::finish() {
  std::array<Vec3, 2> up;
  for (int k = 0; k < 2; ++k) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t i = still_begin_; i < still_end_; ++i) sum += buf_[i].acc[k];
    up[k] = sum / static_cast<double>(still_end_ - still_begin_);
  }
  result_.upper_arm_mounting =
      mounting_from_axes(up[0], principal_axis(shoulder_rates_), config_.upper_arm.mounting);
  result_.forearm_mounting =
      mounting_from_axes(up[1], principal_axis(elbow_rates_), config_.forearm.mounting);
  result_.upper_arm_gyro_bias = bias_[0];
  result_.forearm_gyro_bias = bias_[1];
  result_.done = true;
  state_ = CalibrationState::kTracking;
}

namespace {
/// Rotation (rad) the forearm lifts must add up to, and what 100 % progress shows (3 lifts of
/// ~35° up and down).
constexpr double kLiftAngleMin = 2.0;
constexpr double kLiftAngleFull = 3.6;
/// Rate above which a sample counts for the hinge axis, rad/s.
constexpr double kLiftRate = 0.5;
/// Largest angle between the still pose's gravity and the nominal forearm y, rad (45°).
constexpr double kStartPoseTolerance = 0.785;
}  // namespace

TableTopCalibrator::TableTopCalibrator(const ArmConfig& config, const ArmTrackerParams& params)
    : config_(config),
      params_(params),
      rate_hz_(config.rate_hz),
      still_(still_params(params), config.rate_hz),
      rest_(tracking_rest_params(params), config.rate_hz),
      run_(params, config.rate_hz) {}

void TableTopCalibrator::reset() {
  still_.reset();
  rest_.reset();
  state_ = CalibrationState::kHoldStill;
  buf_.clear();
  run_.reset();
  lift_rates_.clear();
  lift_angle_ = 0.0;
  result_ = {};
}

double TableTopCalibrator::progress() const {
  switch (state_) {
    case CalibrationState::kHoldStill:
      return run_.progress(buf_.size());
    case CalibrationState::kElbowCycles:
      return std::min(1.0, lift_angle_ / kLiftAngleFull);
    default:
      return 1.0;
  }
}

bool TableTopCalibrator::update(const OneImuSample& s) {
  if (state_ == CalibrationState::kTracking) return false;
  buf_.push_back(s);
  const std::size_t idx = buf_.size() - 1;

  if (state_ == CalibrationState::kHoldStill) {
    std::size_t b = 0, e = 0;
    if (run_.update(still_.update(s.gyr, s.acc), idx, b, e)) {
      Vec3 g = Vec3::Zero(), a = Vec3::Zero();
      for (std::size_t i = b; i < e; ++i) {
        g += buf_[i].gyr;
        a += buf_[i].acc;
      }
      const Vec3 up = a.normalized();
      const Vec3 nominal_y = config_.forearm.mounting.row(1).transpose();
      if (up.dot(nominal_y) >= std::cos(kStartPoseTolerance)) {
        still_begin_ = b;
        still_end_ = e;
        bias_ = g / static_cast<double>(e - b);
        up_ = up;
        state_ = CalibrationState::kElbowCycles;
      }
    }
    return false;
  }

  const Vec3 w = s.gyr - bias_;
  if (w.norm() > kLiftRate) {
    lift_rates_.push_back(w);
    lift_angle_ += w.norm() / rate_hz_;
  }
  const bool rest = rest_.update(w, s.acc);
  if (lift_angle_ >= kLiftAngleMin && rest && rest_.rest_duration() >= params_.calibration_rest_s) {
    result_.forearm_mounting =
        table_top_mounting(up_, principal_axis(lift_rates_), config_.forearm.mounting);
    result_.forearm_gyro_bias = bias_;
    result_.done = true;
    state_ = CalibrationState::kTracking;
    return true;
  }
  return false;
}

}  // namespace armtrack::arm
