#include "armtrack/arm/two_segment_ekf.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "armtrack/core/units.hpp"

namespace armtrack::arm {
namespace {

constexpr double kG = units::kStandardGravity;

/// Outlier gate of an M-dimensional update: the normalised innovation squared (χ² with M degrees
/// of freedom, mean M) above kGatePerDim·M + kGateOffset is a knock or a slipped strap, not noise.
constexpr double kGatePerDim = 9.0;
constexpr double kGateOffset = 25.0;

Eigen::Matrix3d skew(const Vec3& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// K such that K·r is the acceleration of a point at r on a body turning with ω, α.
Eigen::Matrix3d rigid_matrix(const Vec3& w, const Vec3& a) {
  const Eigen::Matrix3d W = skew(w);
  return skew(a) + W * W;
}

Quat rotate_by_rate(const Quat& q, const Vec3& rate, double dt) {
  return (q * quat_from_rotvec(rate * dt)).normalized();
}

}  // namespace

TwoSegmentEkf::TwoSegmentEkf(const TwoSegmentEkfParams& params)
    : p(params), dt_(1.0 / params.rate_hz) {
  P_.setZero();
}

void TwoSegmentEkf::init(const TwoSegmentEkfInit& in) {
  P_.setZero();
  for (int s = 0; s < 2; ++s) {
    m_[s] = in.mounting[s].normalized();
    // N-pose: segment = body, so sensor → body = sensor → segment.
    C_[s] = in.given_orientation ? in.orientation[s].normalized() : m_[s];
    bg_[s] = in.gyro_bias[s];
    ba_[s].setZero();
    sg_[s].setZero();
    sa_[s].setZero();
    p_[s] = in.sensor_position[s];
    len_[s] = in.length[s];
    const Vec3 var(in.tilt_sigma * in.tilt_sigma, in.tilt_sigma * in.tilt_sigma,
                   in.heading_sigma * in.heading_sigma);
    const int th = kTheta + 3 * s, mo = kM + 3 * s;
    // Orientation and mounting errors start as the same rotation (body = segment frame now).
    P_.block<3, 3>(th, th) = var.asDiagonal();
    P_.block<3, 3>(mo, mo) = var.asDiagonal();
    if (in.given_orientation) {
      P_.block<3, 3>(mo, mo).diagonal() = in.mounting_sigma[s].cwiseProduct(in.mounting_sigma[s]);
    } else {
      P_.block<3, 3>(th, mo) = var.asDiagonal();
      P_.block<3, 3>(mo, th) = var.asDiagonal();
    }
    P_.block<3, 3>(kBg + 3 * s, kBg + 3 * s)
        .diagonal()
        .setConstant(in.gyro_bias_sigma * in.gyro_bias_sigma);
    P_.block<3, 3>(kBa + 3 * s, kBa + 3 * s)
        .diagonal()
        .setConstant(in.acc_bias_sigma * in.acc_bias_sigma);
    P_.block<3, 3>(kP + 3 * s, kP + 3 * s)
        .diagonal()
        .setConstant(in.sensor_position_sigma[s] * in.sensor_position_sigma[s]);
    P_.block<3, 3>(kS + 3 * s, kS + 3 * s)
        .diagonal()
        .setConstant(in.gyro_scale_sigma * in.gyro_scale_sigma);
    P_.block<3, 3>(kSa + 3 * s, kSa + 3 * s)
        .diagonal()
        .setConstant(in.acc_scale_sigma * in.acc_scale_sigma);
  }
  acc_scale_on_ = in.acc_scale_sigma > 0;
  started_ = false;
}

Quat TwoSegmentEkf::segment(int s) const {
  return (C_[s] * m_[s].conjugate()).normalized();
}

void TwoSegmentEkf::update(const std::array<Vec3, 2>& gyr, const std::array<Vec3, 2>& acc,
                           const std::array<Vec3, 2>& alpha, bool rest, bool use_acc) {
  if (started_) {
    std::array<Vec3, 2> rate;
    for (int s = 0; s < 2; ++s) rate[s] = corrected_rate(s, 0.5 * (prev_gyr_[s] + gyr[s]));
    propagate(rate, rest && p.hold_at_rest);
  }
  started_ = true;
  prev_gyr_ = gyr;
  std::array<Vec3, 2> w;
  for (int s = 0; s < 2; ++s) w[s] = corrected_rate(s, gyr[s]);
  if (use_acc) update_acc(w, alpha, acc);
  update_hinge();
  if (rest) update_rest(gyr);
}

void TwoSegmentEkf::propagate(const std::array<Vec3, 2>& rate, bool hold) {
  // P ← F P Fᵀ + Q with F = I + G, G nonzero only in the orientation rows (the bias and scale
  // columns): written out block by block (F P Fᵀ = B + B Gᵀ with B = P + G P, symmetric P).
  std::array<Eigen::Matrix3d, 2> gb, gs;
  for (int s = 0; s < 2; ++s) {
    // A sample the caller found quiet on both sides of it does not turn: holding the orientation
    // there stops the angle random walk of the gyro noise during rests. (A causal rest flag would
    // not do: the detector sees a movement begin a few samples late.)
    if (hold) continue;
    C_[s] = rotate_by_rate(C_[s], rate[s], dt_);
    const Eigen::Matrix3d R = C_[s].toRotationMatrix();
    gb[static_cast<std::size_t>(s)] = -R * dt_;
    // true rate ≈ measured − b − s⊙rate: a scale error turns the sensor by −diag(rate)·δs·dt.
    gs[static_cast<std::size_t>(s)] = -R * rate[s].asDiagonal() * dt_;
  }
  if (!hold) {
    for (int s = 0; s < 2; ++s) {  // B = P + G P: the orientation rows
      const auto i = static_cast<std::size_t>(s);
      const Eigen::Matrix<double, 3, kN> rows = gb[i] * P_.middleRows<3>(kBg + 3 * s) +
                                                gs[i] * P_.middleRows<3>(kS + 3 * s);
      P_.middleRows<3>(kTheta + 3 * s) += rows;
    }
    for (int s = 0; s < 2; ++s) {  // B + B Gᵀ: the orientation columns
      const auto i = static_cast<std::size_t>(s);
      const Eigen::Matrix<double, kN, 3> cols = P_.middleCols<3>(kBg + 3 * s) * gb[i].transpose() +
                                                P_.middleCols<3>(kS + 3 * s) * gs[i].transpose();
      P_.middleCols<3>(kTheta + 3 * s) += cols;
    }
  }
  for (int s = 0; s < 2; ++s) {
    if (!hold) P_.diagonal().segment<3>(kTheta + 3 * s).array() += p.gyro_noise * p.gyro_noise * dt_;
    P_.diagonal().segment<3>(kBg + 3 * s).array() += p.gyro_bias_walk * p.gyro_bias_walk * dt_;
    P_.diagonal().segment<3>(kBa + 3 * s).array() += p.acc_bias_walk * p.acc_bias_walk * dt_;
    P_.diagonal().segment<3>(kS + 3 * s).array() += p.gyro_scale_walk * p.gyro_scale_walk * dt_;
    if (acc_scale_on_)
      P_.diagonal().segment<3>(kSa + 3 * s).array() += p.acc_scale_walk * p.acc_scale_walk * dt_;
  }
}

void TwoSegmentEkf::update_acc(const std::array<Vec3, 2>& w, const std::array<Vec3, 2>& alpha,
                               const std::array<Vec3, 2>& f) {
  // Gravity's reaction plus the shoulder's acceleration (zero on a fixed shoulder), body frame.
  const Vec3 g_up = Vec3(0, 0, kG) + shoulder_acc_;
  const double white = p.acc_noise * p.acc_noise / dt_;
  Eigen::Matrix<double, 6, 1> y;
  Eigen::Matrix<double, 6, kN> H = Eigen::Matrix<double, 6, kN>::Zero();
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();

  // Upper arm: rigid rotation about the shoulder.
  const Eigen::Matrix3d Cu = C_[0].toRotationMatrix();
  const Eigen::Matrix3d Mu = m_[0].toRotationMatrix();  // sensor → segment
  const Eigen::Matrix3d Ku = rigid_matrix(w[0], alpha[0]);
  // Each accelerometer measures (1 + s)⊙(its true specific force) + b: the rows of the other
  // states' derivatives scale by 1 + s (the scale's own derivative is the true specific force).
  const Vec3 ku = Vec3::Ones() + sa_[0];
  const Vec3 kin_u = Ku * (Mu.transpose() * p_[0]);
  const Vec3 true_u = kin_u + Cu.transpose() * g_up;
  y.head<3>() = f[0] - (ku.cwiseProduct(true_u) + ba_[0]);
  H.block<3, 3>(0, kTheta) = ku.asDiagonal() * (Cu.transpose() * skew(g_up));
  H.block<3, 3>(0, kBa) = Eigen::Matrix3d::Identity();
  H.block<3, 3>(0, kP) = ku.asDiagonal() * (Ku * Mu.transpose());
  if (acc_scale_on_) H.block<3, 3>(0, kSa) = true_u.asDiagonal();
  const double su = p.acc_model_floor * p.acc_model_floor +
                    std::pow(p.acc_model_rel * kin_u.norm(), 2) + white +
                    p.alpha_sigma * p.alpha_sigma * p_[0].squaredNorm();
  R.block<3, 3>(0, 0).diagonal().setConstant(su);

  // Forearm: the elbow's acceleration (from the upper arm) plus its own rotation about it.
  const Eigen::Matrix3d Cf = C_[1].toRotationMatrix();
  const Eigen::Matrix3d Mf = m_[1].toRotationMatrix();
  const Eigen::Matrix3d Kf = rigid_matrix(w[1], alpha[1]);
  const Vec3 elbow_u = Mu.transpose() * Vec3(0, 0, -len_[0]);
  const Vec3 a_elbow = Cu * (Ku * elbow_u);  // body frame
  const Vec3 kin_f_own = Kf * (Mf.transpose() * p_[1]);
  const Vec3 v_f = a_elbow + g_up;
  const Vec3 kf = Vec3::Ones() + sa_[1];
  const Vec3 true_f = Cf.transpose() * v_f + kin_f_own;
  y.tail<3>() = f[1] - (kf.cwiseProduct(true_f) + ba_[1]);
  H.block<3, 3>(3, kTheta + 3) = kf.asDiagonal() * (Cf.transpose() * skew(v_f));
  H.block<3, 3>(3, kTheta) = kf.asDiagonal() * (-Cf.transpose() * skew(a_elbow));
  H.block<3, 3>(3, kBa + 3) = Eigen::Matrix3d::Identity();
  H.block<3, 3>(3, kP + 3) = kf.asDiagonal() * (Kf * Mf.transpose());
  if (acc_scale_on_) H.block<3, 3>(3, kSa + 3) = true_f.asDiagonal();
  // The elbow sits at (0, 0, −l) in the upper arm's segment frame, Muᵀ·(0, 0, −l) in its sensor
  // frame: the upper arm's mounting (all three axes, the one about the hinge included, which the
  // hinge constraint cannot see) moves the elbow the forearm accelerometer feels.
  // m ← exp(δ)·m turns Muᵀ·e into Muᵀ·(e + e × δ).
  H.block<3, 3>(3, kM) =
      kf.asDiagonal() * (Cf.transpose() * Cu * Ku * Mu.transpose() * skew(Vec3(0, 0, -len_[0])));
  const double kin_f = (Cf.transpose() * a_elbow + kin_f_own).norm();
  const double sf = p.acc_model_floor * p.acc_model_floor + std::pow(p.acc_model_rel * kin_f, 2) +
                    white +
                    p.alpha_sigma * p.alpha_sigma * (p_[1].squaredNorm() + len_[0] * len_[0]);
  R.block<3, 3>(3, 3).diagonal().setConstant(sf);
  common_product_ = (Cu * y.head<3>()).dot(Cf * y.tail<3>());
  common_residual_var_ = 0.25 * (su + sf);
  if (shoulder_sigma_ > 0) {
    // The unknown part of the shoulder's acceleration, a body-frame vector common to both
    // sensors: Cuᵀ·e and Cfᵀ·e, correlated.
    const double v = shoulder_sigma_ * shoulder_sigma_;
    R.block<3, 3>(0, 0).diagonal().array() += v;
    R.block<3, 3>(3, 3).diagonal().array() += v;
    R.block<3, 3>(0, 3) = v * Cu.transpose() * Cf;
    R.block<3, 3>(3, 0) = R.block<3, 3>(0, 3).transpose();
  }
  correct<6>(y, H, R, innovation_.acc.data());
}

void TwoSegmentEkf::update_hinge() {
  const Eigen::Matrix3d Su = (C_[0] * m_[0].conjugate()).toRotationMatrix();  // segment → body
  const Eigen::Matrix3d Sf = (C_[1] * m_[1].conjugate()).toRotationMatrix();
  const Vec3 u = Su.col(0);  // hinge axis (upper arm x)
  const Vec3 v = Sf.col(2);  // forearm long axis
  Eigen::Matrix<double, 1, 1> y;
  y(0) = -u.dot(v);
  Eigen::Matrix<double, 1, kN> H = Eigen::Matrix<double, 1, kN>::Zero();
  H.block<1, 3>(0, kTheta) = u.cross(v).transpose();
  H.block<1, 3>(0, kTheta + 3) = v.cross(u).transpose();
  H.block<1, 3>(0, kM) = v.transpose() * Su * skew(Vec3::UnitX());
  H.block<1, 3>(0, kM + 3) = u.transpose() * Sf * skew(Vec3::UnitZ());
  Eigen::Matrix<double, 1, 1> R;
  R(0) = p.hinge_sigma * p.hinge_sigma;
  correct<1>(y, H, R);
}

void TwoSegmentEkf::update_rest(const std::array<Vec3, 2>& gyr) {
  Eigen::Matrix<double, 6, 1> y;
  Eigen::Matrix<double, 6, kN> H = Eigen::Matrix<double, 6, kN>::Zero();
  for (int s = 0; s < 2; ++s) {
    y.segment<3>(3 * s) = gyr[s] - bg_[s];
    H.block<3, 3>(3 * s, kBg + 3 * s) = Eigen::Matrix3d::Identity();
  }
  Eigen::Matrix<double, 6, 6> R =
      Eigen::Matrix<double, 6, 6>::Identity() *
      (p.gyro_noise * p.gyro_noise / dt_ + p.rest_rate_sigma * p.rest_rate_sigma);
  correct<6>(y, H, R);
}

template <int M>
void TwoSegmentEkf::correct(const Eigen::Matrix<double, M, 1>& y,
                            const Eigen::Matrix<double, M, kN>& H,
                            const Eigen::Matrix<double, M, M>& R, double* nis_per_3) {
  // H is block-sparse (each measurement sees a few 3-state blocks): P Hᵀ and H P Hᵀ over the
  // blocks it touches only.
  Eigen::Matrix<double, kN, M> PHt = Eigen::Matrix<double, kN, M>::Zero();
  for (int b = 0; b < kN; b += 3)
    if (!H.template middleCols<3>(b).isZero(0.0))
      PHt.noalias() += P_.template middleCols<3>(b) * H.template middleCols<3>(b).transpose();
  Eigen::Matrix<double, M, M> S = R;
  for (int b = 0; b < kN; b += 3)
    if (!H.template middleCols<3>(b).isZero(0.0))
      S.noalias() += H.template middleCols<3>(b) * PHt.template middleRows<3>(b);
  // Gate gross outliers (a knock on the sensor, a slipped strap): scale R up instead of trusting.
  Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  const double nis = y.dot(llt.solve(y));
  if constexpr (M % 3 == 0) {
    if (nis_per_3 != nullptr) {
      for (int b = 0; b < M; b += 3)
        nis_per_3[b / 3] = y.template segment<3>(b).dot(
            S.template block<3, 3>(b, b).ldlt().solve(y.template segment<3>(b)));
    }
  }
  const double gate = kGatePerDim * M + kGateOffset;
  if (nis > gate) {
    S += R * (nis / gate - 1.0);
    llt.compute(S);
  }
  // With S = L Lᵀ and W = L⁻¹ (PHᵀ)ᵀ: K = PHᵀ S⁻¹ = Wᵀ L⁻¹, and the covariance update
  // P − K H P = P − Wᵀ W (the Joseph form's value for this optimal K), symmetric by construction.
  Eigen::Matrix<double, M, kN> W = PHt.transpose();
  llt.matrixL().solveInPlace(W);
  Eigen::Matrix<double, M, 1> z = y;
  llt.matrixL().solveInPlace(z);
  const Eigen::Matrix<double, kN, 1> dx = W.transpose() * z;
  P_.template selfadjointView<Eigen::Lower>().rankUpdate(W.transpose(), -1.0);
  P_.template triangularView<Eigen::StrictlyUpper>() = P_.transpose();
  inject(dx);
}

void TwoSegmentEkf::reopen_mounting(int s, double sigma) {
  // P += G·σ²I·Gᵀ with G = [S; I] over (orientation, mounting) of segment s, S = segment → body:
  // the same rotation w, seen in the body frame (S w) and in the segment frame (w).
  const Eigen::Matrix3d Sm = segment(s).toRotationMatrix();
  const double v = sigma * sigma;
  const int th = kTheta + 3 * s, mo = kM + 3 * s;
  P_.block<3, 3>(th, th) += v * Sm * Sm.transpose();
  P_.block<3, 3>(th, mo) += v * Sm;
  P_.block<3, 3>(mo, th) += v * Sm.transpose();
  P_.block<3, 3>(mo, mo) += v * Eigen::Matrix3d::Identity();
}

void TwoSegmentEkf::inject(const Eigen::Matrix<double, kN, 1>& dx) {
  for (int s = 0; s < 2; ++s) {
    C_[s] = (quat_from_rotvec(dx.segment<3>(kTheta + 3 * s)) * C_[s]).normalized();
    bg_[s] += dx.segment<3>(kBg + 3 * s);
    ba_[s] += dx.segment<3>(kBa + 3 * s);
    m_[s] = (quat_from_rotvec(dx.segment<3>(kM + 3 * s)) * m_[s]).normalized();
    p_[s] += dx.segment<3>(kP + 3 * s);
    sg_[s] += dx.segment<3>(kS + 3 * s);
    sa_[s] += dx.segment<3>(kSa + 3 * s);
  }
}

}  // namespace armtrack::arm
