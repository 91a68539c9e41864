#include "armtrack/arm/free_motion_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "armtrack/fusion/armtrack_filter.hpp"
#include "armtrack/fusion/vqf.hpp"

namespace armtrack::arm {
namespace {

/// The hinge-angle filter must have had gravity for this long before its sign test counts, s.
constexpr double kMinGravitySeconds = 1.0;
/// Below this horizontal length the hinge gives the body no heading at the start (it is vertical):
/// the body then takes the upper arm filter's heading.
constexpr double kMinHorizontalHinge = 0.3;

double ratio_conf(double limit, double value) {
  if (!(value > 0)) return 1.0;
  return std::clamp(limit / value, 0.0, 1.0);
}

/// Mounting with x exactly along `hinge` (a measured axis) and z along the nominal mounting's z
/// made orthogonal to it (the long axis is not measured by the hinge).
Eigen::Matrix3d mounting_with_hinge(const Vec3& hinge, const Eigen::Matrix3d& nominal) {
  const Vec3 x = hinge.normalized();
  Vec3 z = nominal.row(2).transpose();
  if ((z - z.dot(x) * x).norm() < 0.2) z = nominal.row(1).transpose().cross(x);
  return mounting_with_x(x, z);
}

}  // namespace

Eigen::Matrix3d mounting_with_x(const Vec3& x_axis, const Vec3& z_hint) {
  const Vec3 x = x_axis.normalized();
  const Vec3 z = (z_hint - z_hint.dot(x) * x).normalized();
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = z.cross(x).transpose();
  r.row(2) = z.transpose();
  return r;
}

FreeMotionTracker::FreeMotionTracker(const ArmConfig& config, const FreeMotionParams& params)
    : config_(config), p_(params) {
  p_.hinge.rate_hz = config.rate_hz;
  smoothing_ =
      static_cast<std::size_t>(std::max(1L, std::lround(p_.fit_smoothing_s * config.rate_hz)));

  for (auto& f : filter_)
    f = std::make_unique<fusion::Vqf>(fusion::armtrack_params(), config.rate_hz);
}

FreeMotionTracker::~FreeMotionTracker() = default;
FreeMotionTracker::FreeMotionTracker(FreeMotionTracker&&) noexcept = default;
FreeMotionTracker& FreeMotionTracker::operator=(FreeMotionTracker&&) noexcept = default;

Vec3 FreeMotionTracker::up(int k) const {
  return filter_[static_cast<std::size_t>(k)]->quat6d().conjugate() * Vec3::UnitZ();
}

Vec3 FreeMotionTracker::gyro_bias(int k) const {
  return filter_[static_cast<std::size_t>(k)]->gyro_bias();
}

bool FreeMotionTracker::at_rest() const {
  return filter_[0]->at_rest() && filter_[1]->at_rest();
}

double FreeMotionTracker::hinge_angle() const {
  return hinge_ ? hinge_->angle() - last_rate_ / config_.rate_hz : 0.0;
}

Quat FreeMotionTracker::sensor(int k) const {
  // The filters have integrated this sample's rate over the interval after it; the pose at the
  // sample's instant is one step back along that rate (for the hinge: θ − θ̇·dt).
  const double dt = 1.0 / config_.rate_hz;
  const Quat qu = filter_[0]->quat6d() * quat_from_rotvec(-dt * last_w_[0]);
  if (k == 0 || !hinge_) return (heading_ * qu).normalized();
  return (heading_ * qu * hinge_->relative_at(hinge_->angle() - dt * last_rate_)).normalized();
}

Quat FreeMotionTracker::segment(int k) const {
  return (sensor(k) * mounting_[static_cast<std::size_t>(k)].conjugate()).normalized();
}

std::array<Vec3, 2> FreeMotionTracker::smoothed(const Record& r) {
  recent_.push_back({r.w1, r.w2});
  if (recent_.size() > smoothing_) recent_.pop_front();
  std::array<Vec3, 2> sum{Vec3::Zero(), Vec3::Zero()};
  for (const auto& w : recent_) {
    sum[0] += w[0];
    sum[1] += w[1];
  }
  const double n = static_cast<double>(recent_.size());
  return {sum[0] / n, sum[1] / n};
}

void FreeMotionTracker::update(const std::array<Vec3, 2>& gyr, const std::array<Vec3, 2>& acc) {
  for (std::size_t k = 0; k < 2; ++k) filter_[k]->update(gyr[k], acc[k], nullptr);
  const bool gravity = samples_ >= no_gravity_until_;
  const Record r{gyr[0] - gyro_bias(0), gyr[1] - gyro_bias(1),
                 gravity ? up(0) : Vec3::Zero().eval(), gravity ? up(1) : Vec3::Zero().eval()};
  ++samples_;
  last_w_ = {r.w1, r.w2};
  const std::array<Vec3, 2> ws = smoothed(r);
  const bool informative = r.w1.norm() > p_.motion_rate || r.w2.norm() > p_.motion_rate;
  if (cal_.done) {
    hinge_->update(r.w1, r.w2, r.up1, r.up2);
    last_rate_ = hinge_->rate(r.w1, r.w2);
    if (!informative) return;
    watch_for_slip(Record{ws[0], ws[1], r.up1, r.up2});
    if (!cal_.done || !(p_.refine_interval_s > 0)) return;  // a slip restarted the calibration
    collect(ws, r);
    if (++since_refine_ >= static_cast<std::size_t>(p_.refine_interval_s * config_.rate_hz)) {
      since_refine_ = 0;
      refine();
    }
    return;
  }
  buffer_.push_back(r);
  const auto cap = static_cast<std::size_t>(p_.buffer_s * config_.rate_hz);
  while (buffer_.size() > cap) buffer_.pop_front();
  if (informative) {
    ++informative_;
    collect(ws, r);
  }
  if (++since_estimate_ >= static_cast<std::size_t>(p_.estimate_interval_s * config_.rate_hz)) {
    since_estimate_ = 0;
    estimate();
  }
}

void FreeMotionTracker::collect(const std::array<Vec3, 2>& ws, const Record& r) {
  if (++stride_count_ < stride_) return;
  stride_count_ = 0;
  w1s_.push_back(ws[0]);
  w2s_.push_back(ws[1]);
  up1s_.push_back(r.up1);
  up2s_.push_back(r.up2);
  if (w1s_.size() > p_.axis_samples_max) {
    // Thin evenly: keep every second sample and take every second one from now on.
    for (auto* v : {&w1s_, &w2s_, &up1s_, &up2s_}) {
      std::size_t j = 0;
      for (std::size_t i = 0; i < v->size(); i += 2, ++j) (*v)[j] = (*v)[i];
      v->resize(j);
    }
    stride_ *= 2;
  }
}

double FreeMotionTracker::correlated_samples() const {
  // Samples closer than the correlation time or the smoothing window count as one.
  return std::max(1.0,
                  std::max(p_.correlation_s * config_.rate_hz, static_cast<double>(smoothing_)) /
                      static_cast<double>(stride_));
}

void FreeMotionTracker::refine() {
  // Not while the slip watch sees the joint off its calibrated hinge: the fit would absorb a slip.
  if (slip_held_.counting()) return;
  JointAxisGravity gravity{&up1s_, &up2s_, p_.axis_gyro_sigma, p_.axis_gravity_sigma};
  JointAxisEstimate e = refine_joint_axes(w1s_, w2s_, cal_.axes, correlated_samples(), gravity);
  if (!e.valid || !(e.sigma < cal_.axes.sigma)) return;
  if (e.j1.dot(cal_.axes.j1) < 0) {  // the same hinge, both axes reversed: keep the signs
    e.j1 = -e.j1;
    e.j2 = -e.j2;
  }
  cal_.axes = e;
  // The sensors' relative orientation is kept (θ becomes the twist about the new j2), and so is
  // the segments': their angle θ + offset (the new axes move θ's zero, the shortest rotation
  // j2 → j1; the forearm mounting about its x, which the hinge does not measure, takes it up).
  const double theta_before = hinge_->angle();
  hinge_->set_axes(e.j1, e.j2);
  hinge_offset_ = std::remainder(hinge_offset_ + theta_before - hinge_->angle(),
                                 2.0 * std::numbers::pi);
  // Upper arm: x along the new j1 as at calibration; forearm: x along j2,
  // M_f = Rot(x, −offset) · M_u · R0.
  cal_.upper_arm_mounting = mounting_with_hinge(e.j1, config_.upper_arm.mounting);
  const Eigen::Matrix3d r0 = hinge_->relative_at(0.0).toRotationMatrix();
  cal_.forearm_mounting = quat_from_rotvec(-hinge_offset_ * Vec3::UnitX()).toRotationMatrix() *
                          cal_.upper_arm_mounting * r0;
  mounting_ = {Quat(cal_.upper_arm_mounting), Quat(cal_.forearm_mounting)};
  ++refinements_;
}

void FreeMotionTracker::watch_for_slip(const Record& r) {
  // r: an informative sample, its rates smoothed as the axes' fit saw them.
  const Vec3& j1 = cal_.axes.j1;
  const Vec3& j2 = cal_.axes.j2;
  const double n1 = r.w1.cross(j1).norm(), n2 = r.w2.cross(j2).norm();
  const double v = r.up1.dot(j1) - r.up2.dot(j2);
  const double ratio = std::sqrt(slip_e2_.add((n1 - n2) * (n1 - n2)) /
                                 std::max(slip_s2_.add(0.25 * (n1 + n2) * (n1 + n2)), 1e-12));
  slip_v2_.add(v * v);
  const bool off = ratio > std::max(p_.slip_ratio_factor * ratio_cal_, p_.slip_ratio_min) ||
                   std::sqrt(slip_v2_.value()) >
                       std::max(p_.slip_ratio_factor * vertical_cal_, p_.slip_vertical);
  if (slip_held_.update(off)) {
    ++slips_;
    restart_calibration();
  }
}

void FreeMotionTracker::restart_calibration() {
  // The mountings are re-estimated from the motion after the slip only; the filters (biases)
  // keep running. The slipped sensor's filter holds a wrong inclination until its accelerometer
  // correction has caught up (two of its time constants): until then the samples carry no
  // gravity (up = 0), so neither the axis fit's gravity term nor the sign test uses them.
  no_gravity_until_ = samples_ + static_cast<std::size_t>(2.0 * fusion::armtrack_params().tau_acc *
                                                          config_.rate_hz);
  cal_ = FreeMotionCalibration{};
  hinge_.reset();
  axes_ = JointAxisEstimate{};
  buffer_.clear();
  for (auto* v : {&w1s_, &w2s_, &up1s_, &up2s_}) v->clear();
  stride_ = 1;
  stride_count_ = since_estimate_ = informative_ = 0;
  confidence_ = 0;
  last_rate_ = 0;
  slip_held_.reset();
}

void FreeMotionTracker::estimate() {
  const double motion_conf =
      std::min(1.0, static_cast<double>(informative_) / (p_.min_motion_s * config_.rate_hz));
  if (motion_conf < 1.0) {
    confidence_ = 0.2 * motion_conf;
    return;
  }
  JointAxisGravity gravity{&up1s_, &up2s_, p_.axis_gyro_sigma, p_.axis_gravity_sigma};
  axes_ = estimate_joint_axes(w1s_, w2s_, axes_, correlated_samples(), gravity);
  if (!axes_.valid) return;
  const double axis_conf = ratio_conf(p_.axis_sigma_max, axes_.sigma);
  const double fit_conf =
      ratio_conf(p_.residual_ratio_max, axes_.residual_rms / std::max(axes_.signal_rms, 1e-9));
  confidence_ = 0.2 + 0.3 * std::min(axis_conf, fit_conf);
  if (axis_conf < 1.0 || fit_conf < 1.0) return;

  // Which pairing of the axes' signs is the same physical axis: replay both hypotheses through
  // the hinge-angle filter; the wrong one cannot fit the two gravity directions and the gyros.
  std::array<std::unique_ptr<HingeAngleFilter>, 2> f;
  for (int s = 0; s < 2; ++s) {
    f[s] =
        std::make_unique<HingeAngleFilter>(p_.hinge, axes_.j1, s == 0 ? axes_.j2 : Vec3(-axes_.j2));
    for (const Record& r : buffer_) f[s]->update(r.w1, r.w2, r.up1, r.up2);
  }
  const long min_updates = static_cast<long>(kMinGravitySeconds * config_.rate_hz);
  if (f[0]->gravity_updates() < min_updates) {
    confidence_ = 0.5;
    return;
  }
  const int best = f[0]->mean_nis() <= f[1]->mean_nis() ? 0 : 1;
  const double ratio = f[1 - best]->mean_nis() / std::max(f[best]->mean_nis(), 1e-6);
  const double sign_conf = std::clamp((ratio - 1.0) / (p_.sign_ratio_min - 1.0), 0.0, 1.0);
  const double angle_conf = ratio_conf(p_.angle_sigma_max, f[best]->angle_sigma());
  confidence_ = 0.5 + 0.5 * std::min({sign_conf, angle_conf, axis_conf, fit_conf});
  if (sign_conf < 1.0 || angle_conf < 1.0) return;

  // Confident: fix the mountings (hinge along segment x, signs as the nominal mounting's) and
  // the body's heading, and track from here.
  Vec3 j1 = axes_.j1, j2 = best == 0 ? axes_.j2 : Vec3(-axes_.j2);
  const Vec3 nominal_x = config_.upper_arm.mounting.row(0).transpose();
  if (j1.dot(nominal_x) < 0) {
    j1 = -j1;
    j2 = -j2;
    // The same hinge with both axes reversed: the filter's angle changes sign.
    f[best] = std::make_unique<HingeAngleFilter>(p_.hinge, j1, j2);
    for (const Record& r : buffer_) f[best]->update(r.w1, r.w2, r.up1, r.up2);
  }
  hinge_ = std::move(f[best]);
  cal_.axes = axes_;
  cal_.axes.j1 = j1;
  cal_.axes.j2 = j2;
  cal_.upper_arm_mounting = mounting_with_hinge(j1, config_.upper_arm.mounting);
  cal_.forearm_mounting = mounting_with_hinge(j2, config_.forearm.mounting);
  mounting_ = {Quat(cal_.upper_arm_mounting), Quat(cal_.forearm_mounting)};
  {
    const Quat c =
        Quat(Eigen::Matrix3d(cal_.upper_arm_mounting * hinge_->relative_at(0.0).toRotationMatrix() *
                             cal_.forearm_mounting.transpose()))
            .normalized();
    hinge_offset_ = 2.0 * std::atan2(c.x(), c.w());
  }
  since_refine_ = 0;
  const Vec3 h = filter_[0]->quat6d() * j1;
  const double hn = std::hypot(h.x(), h.y());
  heading_ = hn > kMinHorizontalHinge ? quat_about_z(-std::atan2(h.y(), h.x())) : Quat::Identity();
  confidence_ = 1.0;
  cal_.done = true;
  ++calibrations_;
  ratio_cal_ = axes_.residual_rms / std::max(axes_.signal_rms, 1e-9);
  const double window = p_.slip_window_s * config_.rate_hz;
  slip_e2_ = ExpMean(window, axes_.residual_rms * axes_.residual_rms);
  slip_s2_ = ExpMean(window, axes_.signal_rms * axes_.signal_rms);
  // The vertical mismatch of the fitted axes over the samples they were fitted to.
  double v2 = 0;
  long nv = 0;
  for (std::size_t i = 0; i < up1s_.size(); ++i) {
    if (up1s_[i].isZero() || up2s_[i].isZero()) continue;
    v2 += std::pow(up1s_[i].dot(j1) - up2s_[i].dot(j2), 2);
    ++nv;
  }
  vertical_cal_ = nv > 0 ? std::sqrt(v2 / static_cast<double>(nv)) : 0.0;
  slip_v2_ = ExpMean(window, vertical_cal_ * vertical_cal_);
  slip_held_ = HeldExceedance(p_.slip_hold_s * config_.rate_hz);
  cal_.confidence = confidence_;
  cal_.t = static_cast<double>(samples_) / config_.rate_hz;
  buffer_.clear();  // the fit's samples are kept: refine() goes on from them
}

}  // namespace armtrack::arm
