#include "armtrack/fusion/gyro_scale_kf.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/core/units.hpp"
#include "armtrack/fusion/vqf.hpp"

namespace armtrack::fusion {

using units::deg_to_rad;

namespace {
/// Per forgetting time the scale variance grows by (0.001)² (see GyroScaleParams).
constexpr double kScaleForgettingVar = 1e-6;
}  // namespace

Eigen::Matrix<double, 6, 6> gyro_scale_initial_cov(const VqfParams& p) {
  Eigen::Matrix<double, 6, 6> xp = Eigen::Matrix<double, 6, 6>::Zero();
  const double sb = deg_to_rad(p.bias_sigma_init_dps);
  const double ss = p.gyro_scale.sigma_init;
  xp.diagonal() << sb * sb, sb * sb, sb * sb, std::pow(ss, 2), std::pow(ss, 2), std::pow(ss, 2);
  return xp;
}

void gyro_scale_update(const VqfParams& p, const VqfCoefficients& c, const Vec3& a,
                       const Eigen::Matrix3d& r_now, VqfState& s) {
  // The same measurement as VQF's bias update, extended by the scale-factor columns: the
  // integration error rate is R·(δb − diag(ω)·δs), so H = [R, −R·diag(ω)], both low-passed like the
  // acc.
  GyroScaleState& g = s.scale;
  const double clip = deg_to_rad(p.bias_clip_dps);
  const double u = deg_to_rad(kBiasCovUnitDps);  // to convert VQF's weights to SI
  const Eigen::Matrix3d rd = r_now * s.last_gyr_nb.asDiagonal();
  Eigen::Matrix<double, 2, 1> pred = (r_now * s.bias - rd * g.scale).head<2>();
  Eigen::Matrix<double, 9, 1> r_vec = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r_now.data());
  Eigen::Matrix<double, 9, 1> rd_vec = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(rd.data());
  s.motion_r_lp.step(c.acc_lp, r_vec);
  g.rd_lp.step(c.acc_lp, rd_vec);
  g.pred_lp.step(c.acc_lp, pred);
  const Eigen::Matrix3d r_lp = Eigen::Map<const Eigen::Matrix3d>(r_vec.data());
  const Eigen::Matrix3d rd_lp = Eigen::Map<const Eigen::Matrix3d>(rd_vec.data());

  // The Kalman update runs every `kf_decimation` samples: its input is low-passed with τ_acc, so
  // consecutive samples carry nearly the same information. N× the process noise and 1/N× the
  // measurement noise per update keep the steady state (P ≈ √(q·r)) of the per-sample filter.
  if (++g.kf_count < std::max(p.gyro_scale.kf_decimation, 1)) return;
  const double nd = double(g.kf_count);
  g.kf_count = 0;
  // Random-walk growth, capped at the initial uncertainty as VQF does for the bias.
  const double vb = nd * c.bias_v * u * u;
  const double vs = nd * kScaleForgettingVar * c.ts / p.gyro_scale.forgetting_time;
  for (int i = 0; i < 3; ++i) {
    if (g.p(i, i) < c.bias_p0 * u * u) g.p(i, i) += vb;
    if (g.p(3 + i, 3 + i) < c.scale_p0) g.p(3 + i, 3 + i) += vs;
  }
  Eigen::Matrix<double, 3, 6> h;
  Vec3 e, w;
  if (s.rest_detected && p.rest_bias_est) {
    e = s.rest_last_gyr_lp - s.bias;
    h.setZero();
    h.leftCols<3>().setIdentity();
    w.setConstant(c.bias_rest_w * u * u / nd);
  } else if (p.motion_bias_est) {
    h.leftCols<3>() = r_lp;
    h.rightCols<3>() = -rd_lp;
    const Vec3 hx = h * (Eigen::Matrix<double, 6, 1>() << s.bias, g.scale).finished();
    e.x() = -a.y() / c.ts + pred.x() - hx.x();
    e.y() = a.x() / c.ts + pred.y() - hx.y();
    e.z() = -hx.z();
    w = Vec3(c.bias_motion_w, c.bias_motion_w, c.bias_vertical_w) * (u * u / nd);
  } else {
    return;
  }
  e = e.cwiseMax(-clip).cwiseMin(clip);
  const Eigen::Matrix<double, 6, 3> ph = g.p * h.transpose();
  Eigen::Matrix3d sm = h * ph;
  sm.diagonal() += w;
  const Eigen::Matrix<double, 6, 3> k = ph * sm.inverse();
  const Eigen::Matrix<double, 6, 1> dx = k * e;
  s.bias = (s.bias + dx.head<3>()).cwiseMax(-clip).cwiseMin(clip);
  g.scale = (g.scale + dx.tail<3>()).cwiseMax(-p.gyro_scale.clip).cwiseMin(p.gyro_scale.clip);
  g.p -= k * ph.transpose();
  s.bias_p = g.p.topLeftCorner<3, 3>() / (u * u);
}

}  // namespace armtrack::fusion
