#include "armtrack/arm/free_motion_elbow.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "armtrack/core/units.hpp"
#include "armtrack/fusion/armtrack_filter.hpp"
#include "armtrack/fusion/vqf.hpp"

namespace armtrack::arm {
namespace {

/// Below this horizontal length the flexion axis gives the body no heading (it is vertical).
constexpr double kMinHorizontalAxis = 0.3;

double ratio_conf(double limit, double value) {
  if (!(value > 0)) return 1.0;
  return std::clamp(limit / value, 0.0, 1.0);
}

Eigen::Matrix3d skew(const Vec3& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

ElbowFreeMotionCalibrator::ElbowFreeMotionCalibrator(const ArmConfig& config,
                                                     const ElbowFreeMotionParams& params)
    : config_(config), p_(params) {
  for (auto& f : filter_)
    f = std::make_unique<fusion::Vqf>(fusion::armtrack_params(), config.rate_hz);
}

ElbowFreeMotionCalibrator::~ElbowFreeMotionCalibrator() = default;
ElbowFreeMotionCalibrator::ElbowFreeMotionCalibrator(ElbowFreeMotionCalibrator&&) noexcept =
    default;
ElbowFreeMotionCalibrator& ElbowFreeMotionCalibrator::operator=(
    ElbowFreeMotionCalibrator&&) noexcept = default;

bool ElbowFreeMotionCalibrator::at_rest() const {
  return filter_[0]->at_rest() && filter_[1]->at_rest();
}

std::array<Vec3, 2> ElbowFreeMotionCalibrator::mounting_sigma() const {
  const double a = std::max(p_.axis_sigma_max, axes_.axis_sigma);
  return {Vec3(std::max(a, long_sigma_), a, a), Vec3(a, a, std::max(a, p_.pronation_zero_sigma))};
}

std::vector<TwoImuSample> ElbowFreeMotionCalibrator::take_replay() {
  return std::move(replay_);
}

bool ElbowFreeMotionCalibrator::update(const TwoImuSample& s) {
  if (result_.done) return false;
  const double dt = 1.0 / config_.rate_hz;
  Entry e;
  e.s = s;
  e.w1 = s.gyr[0] - filter_[0]->gyro_bias();
  e.w2 = s.gyr[1] - filter_[1]->gyro_bias();
  for (std::size_t k = 0; k < 2; ++k) filter_[k]->update(s.gyr[k], s.acc[k], nullptr);
  // The filters have integrated this sample's rate over the interval after it: one step back is
  // the orientation at the sample's instant.
  e.q1 = (filter_[0]->quat6d() * quat_from_rotvec(-dt * e.w1)).normalized();
  e.q2 = (filter_[1]->quat6d() * quat_from_rotvec(-dt * e.w2)).normalized();
  e.t = static_cast<double>(samples_++) * dt;
  buf_.push_back(e);
  const auto cap = static_cast<std::size_t>(std::max(p_.window_s, p_.replay_s) * config_.rate_hz);
  while (buf_.size() > cap) buf_.pop_front();
  if (e.w1.norm() > p_.motion_rate || e.w2.norm() > p_.motion_rate) ++informative_;
  ++since_all_starts_;
  ++since_estimate_;
  // A fit runs in slices over the samples after its snapshot; the next starts on the sample
  // after it ends, at the earliest estimate_interval_s after the last one started.
  if (fit_.running()) {
    if (fit_.step(p_.fit_budget)) conclude_fit();
  } else if (since_estimate_ >=
             static_cast<std::size_t>(p_.estimate_interval_s * config_.rate_hz)) {
    since_estimate_ = 0;
    start_fit();
  }
  return result_.done;
}

void ElbowFreeMotionCalibrator::start_fit() {
  const double motion_conf =
      std::min(1.0, static_cast<double>(informative_) / (p_.min_motion_s * config_.rate_hz));
  if (motion_conf < 1.0) {
    confidence_ = 0.2 * motion_conf;
    return;
  }
  // The informative samples of the window, thinned evenly to samples_max.
  const auto window = static_cast<std::size_t>(p_.window_s * config_.rate_hz);
  const std::size_t first = buf_.size() > window ? buf_.size() - window : 0;
  std::vector<std::size_t> idx;
  // The angular acceleration of the lever-arm fit: least-squares slope of the rate over ±m
  // samples (a plain centred difference lets the gyro noise bias the lever arm short).
  const auto m = static_cast<std::size_t>(std::max(1, p_.lever_alpha_half_width));
  const double sum_j2 = static_cast<double>(m * (m + 1) * (2 * m + 1)) / 3.0;
  for (std::size_t i = std::max<std::size_t>(first, m); i + m < buf_.size(); ++i)
    if (buf_[i].w1.norm() > p_.motion_rate || buf_[i].w2.norm() > p_.motion_rate)
      idx.push_back(i);
  const std::size_t stride = std::max<std::size_t>(1, (idx.size() + p_.samples_max - 1) /
                                                          p_.samples_max);
  const auto alpha_at = [&](std::size_t i, int k) {
    Vec3 a = Vec3::Zero();
    for (std::size_t j = 1; j <= m; ++j)
      a += static_cast<double>(j) * (k == 0 ? Vec3(buf_[i + j].w1 - buf_[i - j].w1)
                                            : Vec3(buf_[i + j].w2 - buf_[i - j].w2));
    return Vec3(a * (config_.rate_hz / sum_j2));
  };
  const Vec3 g_earth(0, 0, units::kStandardGravity);
  std::vector<ElbowFitSample> fit;
  lever_.clear();
  for (std::size_t k = 0; k < idx.size(); k += stride) {
    const Entry& e = buf_[idx[k]];
    fit.push_back({e.q1, e.q2, e.w1, e.w2, e.t});
    lever_.push_back({e.q1, e.q2, e.w1, e.w2, alpha_at(idx[k], 0), alpha_at(idx[k], 1),
                      e.s.acc[1] - e.q2.conjugate() * g_earth, e.t});
  }
  fit_corr_ = std::max(1.0, p_.correlation_s * config_.rate_hz / static_cast<double>(stride));
  const bool all_starts =
      !axes_.valid ||
      since_all_starts_ >= static_cast<std::size_t>(p_.all_starts_interval_s * config_.rate_hz);
  if (all_starts) since_all_starts_ = 0;
  fit_all_starts_ = all_starts;
  const Vec3 j1_0 = config_.upper_arm.mounting.row(0).transpose();
  const Vec3 j2_0 = config_.forearm.mounting.row(2).transpose();
  fit_.start(fit, j1_0, j2_0, axes_, fit_corr_, p_.sigmas, all_starts);
  if (!fit_.running()) conclude_fit();
}

void ElbowFreeMotionCalibrator::conclude_fit() {
  const Vec3 j1_0 = config_.upper_arm.mounting.row(0).transpose();
  const Vec3 j2_0 = config_.forearm.mounting.row(2).transpose();
  // The lowest-cost minimum whose elbow lies where arm.json's upper-arm length puts it.
  bool plausible = false;
  ++report_.fits;
  report_.t = buf_.back().t;
  report_.motion_s = static_cast<double>(informative_) / config_.rate_hz;
  report_.length_ratio = 0.0;
  for (ElbowAxesEstimate c : fit_.minima()) {
    if (c.j1.dot(j1_0) < 0) c.j1 = -c.j1;
    if (c.j2.dot(j2_0) < 0) c.j2 = -c.j2;
    fit_elbow_position(c);
    const Vec3 re_perp = elbow_position_ - elbow_position_.dot(c.j1) * c.j1;
    const double ratio = re_perp.norm() / config_.upper_arm.length_m;
    if (report_.length_ratio == 0.0) report_.length_ratio = ratio;
    if (std::abs(ratio - 1.0) <= p_.length_tolerance) {
      axes_ = c;
      plausible = true;
      break;
    }
  }
  lever_.clear();
  report_.plausible = plausible;
  report_.axis_sigma = plausible ? axes_.axis_sigma : 1e9;
  report_.heading_sigma = plausible ? axes_.heading_sigma : 1e9;
  report_.long_sigma = plausible ? long_sigma_ : 1e9;
  if (!plausible) {
    // None fits the arm: start the next fit afresh from the nominal axes.
    axes_ = ElbowAxesEstimate{};
    confidence_ = 0.2;
    return;
  }

  const double conf = std::min({ratio_conf(p_.axis_sigma_max, axes_.axis_sigma),
                                ratio_conf(p_.heading_sigma_max, axes_.heading_sigma),
                                ratio_conf(p_.long_axis_sigma_max, long_sigma_)});
  if (conf >= 1.0 && !fit_all_starts_) {
    // Confident from the last estimate alone: the next fit searches from all starts, and
    // decides (a refined minimum may not be the lowest-cost plausible one).
    since_all_starts_ = static_cast<std::size_t>(p_.all_starts_interval_s * config_.rate_hz);
    confidence_ = 0.2 + 0.8 * 0.99;
    return;
  }
  confidence_ = 0.2 + 0.8 * conf;
  if (conf >= 1.0) finish();
}

void ElbowFreeMotionCalibrator::fit_elbow_position(const ElbowAxesEstimate& axes) {
  // The elbow's position in the upper arm's sensor frame, r_e (Seel et al. 2012's joint
  // position, with the shoulder fixed): the forearm sensor's acceleration (specific force minus
  // gravity, its frame) = R21·(α1 × r_e + ω1 × (ω1 × r_e)) + α2 × r2 + ω2 × (ω2 × r2) + b2,
  // linear in r_e, the forearm sensor's offset from the elbow r2 and its accelerometer bias b2
  // (R21 = sensor 1 → sensor 2 from the filters and the fitted heading; α a smoothed
  // derivative). The elbow lies on the upper arm's long axis: segment z = −r_e across the
  // flexion axis, independent of where the sensors sit.
  constexpr int kN = 9;
  Eigen::Matrix<double, kN, kN> ata = Eigen::Matrix<double, kN, kN>::Zero();
  Eigen::Matrix<double, kN, 1> aty = Eigen::Matrix<double, kN, 1>::Zero();
  for (const LeverSample& e : lever_) {
    const double h = axes.heading + axes.heading_rate * (e.t - axes.t_ref);
    const Eigen::Matrix3d r21 =
        (e.q2.conjugate() * quat_about_z(-h) * e.q1).toRotationMatrix();
    Eigen::Matrix<double, 3, kN> a;
    a.leftCols<3>() = r21 * (skew(e.a1) + skew(e.w1) * skew(e.w1));
    a.middleCols<3>(3) = skew(e.a2) + skew(e.w2) * skew(e.w2);
    a.rightCols<3>() = Eigen::Matrix3d::Identity();
    ata += a.transpose() * a;
    aty += a.transpose() * e.y;
  }
  const Eigen::Matrix<double, kN, kN> cov =
      ata.inverse() * (p_.lever_acc_sigma * p_.lever_acc_sigma * fit_corr_);
  const Eigen::Matrix<double, kN, 1> x = ata.ldlt().solve(aty);
  const Vec3 r = x.head<3>();
  const Vec3& j1 = axes.j1;
  const Vec3 r_perp = r - r.dot(j1) * j1;
  if (r_perp.norm() > 0.05 && cov.allFinite()) {
    const Vec3 e2 = j1.cross(r_perp.normalized());
    long_axis_ = -r_perp.normalized();
    long_sigma_ = std::sqrt(std::max(0.0, e2.dot(cov.topLeftCorner<3, 3>() * e2))) /
                  r_perp.norm();
  } else {
    long_sigma_ = 1e9;
  }
  elbow_position_ = r;
}

void ElbowFreeMotionCalibrator::finish() {
  result_.done = true;
  result_.upper_arm_mounting = mounting_with_x(axes_.j1, long_axis_);
  // Forearm: z the measured pronation axis; x the nominal x across it (the zero of pronation
  // is not observable from motion).
  const Vec3 xf = config_.forearm.mounting.row(0).transpose();
  const Eigen::Matrix3d m = mounting_with_x(axes_.j2, xf);  // x = j2, z = nominal x ⟂ j2
  Eigen::Matrix3d fm;
  fm.row(0) = m.row(2);   // x: the nominal x across the pronation axis
  fm.row(1) = -m.row(1);  // y = z × x
  fm.row(2) = m.row(0);   // z: the pronation axis
  result_.forearm_mounting = fm;
  result_.upper_arm_gyro_bias = filter_[0]->gyro_bias();
  result_.forearm_gyro_bias = filter_[1]->gyro_bias();
  result_.confidence = confidence_;
  result_.t_end = buf_.back().t;

  const auto n = static_cast<std::size_t>(p_.replay_s * config_.rate_hz);
  const std::size_t first = buf_.size() > n ? buf_.size() - n : 0;
  const Entry& e0 = buf_[first];
  const Vec3 h = e0.q1 * axes_.j1;
  const Quat heading = std::hypot(h.x(), h.y()) > kMinHorizontalAxis
                           ? quat_about_z(-std::atan2(h.y(), h.x()))
                           : Quat::Identity();
  const double dh = axes_.heading + axes_.heading_rate * (e0.t - axes_.t_ref);
  replay_q_ = {(heading * e0.q1).normalized(), (heading * quat_about_z(dh) * e0.q2).normalized()};
  replay_.clear();
  replay_.reserve(buf_.size() - first);
  for (std::size_t i = first; i < buf_.size(); ++i) replay_.push_back(buf_[i].s);
  buf_.clear();
}

}  // namespace armtrack::arm
