#include "armtrack/arm/moving_trunk.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/core/units.hpp"
#include "armtrack/fusion/armtrack_filter.hpp"
#include "armtrack/fusion/vqf.hpp"

namespace armtrack::arm {
namespace {

constexpr double kG = units::kStandardGravity;
constexpr int kAlphaHalf = 3;  ///< the torso's angular acceleration: slope over ±3 samples
/// Time constants, s: the disturbance level; the high-pass of the heading fit's accelerations;
/// the heading fit's memory.
constexpr double kResidualTau = 0.5;
constexpr double kHighPassTau = 2.0;
constexpr double kHeadingTau = 200.0;
/// 1σ of the nominal mounting's heading (a sternum strap put on square), rad, and of one
/// sample of the upper arm's estimate of the shoulder's acceleration (its lever-arm model), m/s².
constexpr double kHeadingPriorSigma = 0.15;
constexpr double kArmShoulderAccSigma = 0.2;
/// A common residual (the innovations' product, per axis) below this many times the model's own
/// σ² of their mean is model error.
constexpr double kResidualExcess = 0.5;
/// σ of the torso's estimate of the shoulder's acceleration: tilt error of its filter and the
/// lever arm (m/s², and relative).
constexpr double kTorsoAccFloor = 0.1;
constexpr double kTorsoAccRel = 0.05;
/// Torso gyro bias: samples at least this far into a rest, s; the average's memory, samples.
constexpr double kRestSettleS = 0.3;
constexpr long kRestSamplesMax = 3000;
/// The first gyro bias: the mean over the first still kStillWindowS (the start protocol's
/// N-pose), still = the spread (RMS over the axes) of the gyro and the accelerometer below these.
constexpr double kStillWindowS = 3.0;
constexpr double kStillGyroSpread = 0.05;  // rad/s
constexpr double kStillAccSpread = 0.15;   // m/s²
/// Time constant of the torso accelerometer's bias estimate, s.
constexpr double kAccBiasTau = 20.0;
/// The torso filter's inclination time constant, s.
constexpr double kTorsoTauAcc = 10.0;

/// Acceleration of the point at r on a body turning with ω, α (relative to its origin).
Vec3 rigid(const Vec3& w, const Vec3& a, const Vec3& r) {
  return a.cross(r) + w.cross(w.cross(r));
}

}  // namespace

MovingTrunk::MovingTrunk(const ArmConfig& config, std::size_t delay)
    : config_(config),
      delay_(std::max<std::size_t>(delay, kAlphaHalf)),
      torso_rest_(RestDetectorParams{}, config.rate_hz),
      residual_ms_(kResidualTau * config.rate_hz),
      residual_var_(kResidualTau * config.rate_hz) {
  if (config.torso_imu) {
    // The trunk's accelerations (starting, stopping, turning) last seconds: a slower inclination
    // correction than an arm's, and no bias estimate from it in motion (its rests give one).
    fusion::VqfParams p = fusion::armtrack_params();
    p.tau_acc = kTorsoTauAcc;
    p.motion_bias_est = false;
    torso_ = std::make_unique<fusion::Vqf>(p, config.rate_hz);
  }
}
MovingTrunk::~MovingTrunk() = default;
MovingTrunk::MovingTrunk(MovingTrunk&&) noexcept = default;
MovingTrunk& MovingTrunk::operator=(MovingTrunk&&) noexcept = default;

void MovingTrunk::add_torso(const ImuSample* torso) {
  if (!torso_) return;
  Entry e;
  if (torso && torso_rest_samples_ == 0) first_bias(*torso);
  if (torso) {
    // The trunk's rests (the start protocol's among them) give the gyro bias, as the N-pose does
    // for the arm: an average over every rest sample (≥ kRestSettleS into the rest).
    if (torso_rest_.update(torso->gyr - torso_bias_, torso->acc) &&
        torso_rest_.rest_duration() >= kRestSettleS) {
      torso_rest_samples_ = std::min(torso_rest_samples_ + 1, kRestSamplesMax);
      torso_bias_ += (torso->gyr - torso_bias_) / static_cast<double>(torso_rest_samples_);
    }
    const Vec3 gyr = torso->gyr - torso_bias_;
    const Vec3 acc = torso->acc - torso_acc_bias_;
    torso_->update(gyr, acc, nullptr);
    // The accelerometer's bias: the filter levels the earth-frame mean of the specific force, so
    // a bias fixed in the sensor shows as a mismatch in the sensor frame once the trunk has
    // turned (the filter's level lags the bias' new direction) and along gravity at any time.
    const Vec3 r = acc - torso_->quat6d().conjugate() * Vec3(0, 0, kG);
    if (torso_rest_samples_ > 0) torso_acc_bias_ += r / (kAccBiasTau * config_.rate_hz);
    e.valid = true;
    e.gyr = gyr - torso_->gyro_bias();
    e.acc = acc;
    // The filter has integrated this sample's rate over the interval after it: step back to
    // the sample's instant (docs/arm.md, free-motion 'Timing').
    e.q = (torso_->quat6d() * quat_from_rotvec(-e.gyr / config_.rate_hz)).normalized();
  }
  buf_.push_back(e);
  while (buf_.size() > delay_ + kAlphaHalf + 1) buf_.pop_front();
}

void MovingTrunk::first_bias(const ImuSample& torso) {
  const auto add = [&](const Vec3& g, const Vec3& a, double sign) {
    still_sum_g_ += sign * g;
    still_sum_g2_ += sign * g.cwiseProduct(g);
    still_sum_a_ += sign * a;
    still_sum_a2_ += sign * a.cwiseProduct(a);
  };
  still_.emplace_back(torso.gyr, torso.acc);
  add(torso.gyr, torso.acc, 1.0);
  const auto window = static_cast<std::size_t>(std::round(kStillWindowS * config_.rate_hz));
  if (still_.size() > window) {
    add(still_.front().first, still_.front().second, -1.0);
    still_.pop_front();
  }
  if (still_.size() < window) return;
  const double n = static_cast<double>(still_.size());
  const Vec3 mg = still_sum_g_ / n, ma = still_sum_a_ / n;
  const double sg = std::sqrt(std::max(0.0, (still_sum_g2_ / n - mg.cwiseProduct(mg)).sum()));
  const double sa = std::sqrt(std::max(0.0, (still_sum_a2_ / n - ma.cwiseProduct(ma)).sum()));
  if (sg > kStillGyroSpread || sa > kStillAccSpread) return;
  torso_bias_ = mg;
  torso_rest_samples_ = static_cast<long>(n);
  still_.clear();
}

void MovingTrunk::start() {
  started_ = torso_ && !buf_.empty() && buf_.back().valid;
  if (!started_) return;
  q_cal_ = buf_.back().q;
  acc_bias_cal_ = torso_acc_bias_;
  // Sensor → trunk (= body now) is the nominal mounting: the yaw that takes the torso filter's
  // earth there.
  const Eigen::Matrix3d r = config_.torso.mounting * q_cal_.toRotationMatrix().transpose();
  const double h0 = std::atan2(r(1, 0) - r(0, 1), r(0, 0) + r(1, 1));
  heading_energy_ = std::pow(kArmShoulderAccSigma / kHeadingPriorSigma, 2);
  heading_sum_ = std::polar(heading_energy_, h0);
  mean_t_.setZero();
  mean_a_.setZero();
}

void MovingTrunk::before_update(TwoSegmentEkf& ekf, bool live, const Vec3& gyr_ua,
                                const Vec3& alpha_ua, const Vec3& acc_ua) {
  const double excess = residual_excess();
  torso_sigma_ = 0.0;
  shoulder_acc_.setZero();
  const std::size_t n = buf_.size();
  if (!started_ || !live || n < delay_ + kAlphaHalf + 1) {
    ekf.set_shoulder(Vec3::Zero(), std::sqrt(excess));
    return;
  }
  const std::size_t i0 = n - 1 - delay_;
  const Entry& e = buf_[i0];
  bool ok = e.valid;
  Vec3 num = Vec3::Zero();
  double den = 0.0;
  for (int j = -kAlphaHalf; j <= kAlphaHalf; ++j) {
    const Entry& x = buf_[static_cast<std::size_t>(static_cast<long>(i0) + j)];
    ok = ok && x.valid;
    num += j * x.gyr;
    den += j * j;
  }
  if (!ok) {
    ekf.set_shoulder(Vec3::Zero(), std::sqrt(excess));
    return;
  }
  const Vec3 alpha_t = num / (den / config_.rate_hz);
  const double h = heading();
  // Sensor → trunk: the trunk is the body frame at start().
  const Eigen::Matrix3d mount = (quat_about_z(h) * q_cal()).toRotationMatrix();
  const Vec3 to_shoulder = mount.transpose() * (-config_.torso.sensor_position_m);
  const Vec3 f_shoulder = e.acc + rigid(e.gyr, alpha_t, to_shoulder);
  const Vec3 a_earth = e.q * f_shoulder - Vec3(0, 0, kG);  // torso filter's earth
  const Vec3 a_body = quat_about_z(h) * a_earth;
  // Its σ: the torso filter's tilt and the lever arm, and the heading's σ on the horizontal part.
  torso_sigma_ = std::hypot(kTorsoAccFloor, kTorsoAccRel * a_body.norm(),
                            a_body.head<2>().norm() * heading_sigma());
  ekf.set_shoulder(a_body, std::hypot(torso_sigma_, std::sqrt(excess)));
  shoulder_acc_ = a_body;

  // The heading between the torso's earth and the body: the shoulder's horizontal acceleration
  // seen by the torso and by the upper arm (its accelerometer minus its own modelled motion),
  // high-passed (a constant tilt error of either filter is not a heading), correlated.
  const Eigen::Matrix3d Cu = ekf.sensor(0).toRotationMatrix();
  const Vec3 w = ekf.corrected_rate(0, gyr_ua);
  const Vec3 own = rigid(w, alpha_ua, ekf.mounting(0).conjugate() * ekf.sensor_position(0));
  const Vec3 a_arm = Cu * (acc_ua - ekf.acc_bias(0) - own) - Vec3(0, 0, kG);
  const double dt = 1.0 / config_.rate_hz;
  const double k_hp = dt / kHighPassTau;
  mean_t_ += k_hp * (a_earth.head<2>() - mean_t_);
  mean_a_ += k_hp * (a_arm.head<2>() - mean_a_);
  const Eigen::Vector2d dt2 = a_earth.head<2>() - mean_t_, da2 = a_arm.head<2>() - mean_a_;
  const std::complex<double> zt(dt2.x(), dt2.y()), za(da2.x(), da2.y());
  const double keep = 1.0 - dt / kHeadingTau;
  heading_sum_ = heading_sum_ * keep + std::conj(zt) * za;
  heading_energy_ = heading_energy_ * keep + std::norm(zt);
}

Quat MovingTrunk::q_cal() const {
  // At start() the filter levelled the sensor's gravity u = q⁻¹·z with the bias then unknown
  // inside it; u* is that direction without the part of the bias learnt since.
  const Vec3 u = q_cal_.conjugate() * Vec3::UnitZ();
  const Vec3 u_true = (kG * u - (torso_acc_bias_ - acc_bias_cal_)).normalized();
  return (q_cal_ * Quat::FromTwoVectors(u_true, u)).normalized();
}

double MovingTrunk::heading_sigma() const {
  return std::min(units::kPi, kArmShoulderAccSigma / std::sqrt(heading_energy_));
}

void MovingTrunk::after_update(const TwoSegmentEkf& ekf) {
  // The two innovations' product, not their mean's square: a common acceleration shows in both,
  // one sensor's own error (a strap slip) in one only and averages out of the product.
  residual_ms_.add(ekf.common_residual_product());
  residual_var_.add(ekf.common_residual_var());
}

Quat MovingTrunk::trunk_to_body() const {
  if (!started_ || buf_.empty() || !buf_.back().valid) return Quat::Identity();
  const Quat y = quat_about_z(heading());
  return (y * buf_.back().q * q_cal().conjugate() * y.conjugate()).normalized();
}

double MovingTrunk::residual_excess() const {
  return std::max(0.0, residual_ms_.value() / 3.0 - kResidualExcess * residual_var_.value());
}

double MovingTrunk::disturbance_sigma() const {
  return std::hypot(torso_sigma_, std::sqrt(residual_excess()));
}

}  // namespace armtrack::arm
