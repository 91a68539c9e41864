#include "armtrack/arm/hinge_angle_filter.hpp"

#include <cmath>
#include <numbers>

namespace armtrack::arm {
namespace {

/// Innovations beyond this normalised size (χ², 1 degree of freedom) are a knock or a fast
/// acceleration, not noise: their weight is reduced instead of trusted.
constexpr double kGate = 16.0;

double wrap(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

}  // namespace

HingeAngleFilter::HingeAngleFilter(const HingeAngleFilterParams& params, const Vec3& j1,
                                   const Vec3& j2)
    : p_(params),
      j1_(j1.normalized()),
      j2_(j2.normalized()),
      r0_(quat_from_two_vectors(j2.normalized(), j1.normalized())),
      dt_(1.0 / params.rate_hz) {
  init(0.0, std::numbers::pi);
}

void HingeAngleFilter::init(double theta, double sigma) {
  theta_ = theta;
  bias_ = 0;
  P_.setZero();
  P_(0, 0) = sigma * sigma;
  P_(1, 1) = p_.bias_init * p_.bias_init;
  nis_sum_ = 0;
  nis_count_ = 0;
}

void HingeAngleFilter::set_axes(const Vec3& j1, const Vec3& j2) {
  const Quat current = relative();
  j1_ = j1.normalized();
  j2_ = j2.normalized();
  r0_ = quat_from_two_vectors(j2_, j1_);
  // current ≈ r0 · Rot(j2, θ): θ is the twist of r0⁻¹ · current about j2.
  const Quat d = (r0_.conjugate() * current).normalized();
  theta_ = wrap(2.0 * std::atan2(d.vec().dot(j2_), d.w()));
}

Quat HingeAngleFilter::relative_at(double theta) const {
  return (r0_ * quat_from_rotvec(j2_ * theta)).normalized();
}

bool HingeAngleFilter::gravity_angle(const Vec3& up1, const Vec3& up2, double* theta,
                                     double* sigma) const {
  // up1 = R0 · Rot(j2, θ) · up2: both sides in sensor 2's frame, projected on the plane ⊥ j2.
  const Vec3 u = r0_.conjugate() * up1;
  const Vec3 a = up2 - up2.dot(j2_) * j2_;
  const Vec3 b = u - u.dot(j2_) * j2_;
  const double na = a.norm(), nb = b.norm();
  if (na < p_.min_horizontal || nb < p_.min_horizontal) return false;
  *theta = std::atan2(j2_.dot(a.cross(b)), a.dot(b));
  *sigma = p_.gravity_sigma * std::sqrt(1.0 / (na * na) + 1.0 / (nb * nb));
  return true;
}

void HingeAngleFilter::update(const Vec3& w1, const Vec3& w2, const Vec3& up1, const Vec3& up2) {
  // Predict: θ ← θ + (j2·ω2 − j1·ω1 − b)·dt.
  theta_ += rate(w1, w2) * dt_;
  Eigen::Matrix2d F;
  F << 1.0, -dt_, 0.0, 1.0;
  P_ = F * P_ * F.transpose();
  P_(0, 0) += p_.gyro_noise * p_.gyro_noise * dt_;
  P_(1, 1) += p_.bias_walk * p_.bias_walk * dt_;

  double z = 0, sz = 0;
  if (!gravity_angle(up1, up2, &z, &sz)) return;
  const double y = wrap(z - theta_);
  double r = sz * sz;
  double s = P_(0, 0) + r;
  const double nis = y * y / s;
  nis_sum_ += std::min(nis, kGate);
  ++nis_count_;
  if (nis > kGate) {
    r *= nis / kGate;
    s = P_(0, 0) + r;
  }
  const Eigen::Vector2d k = P_.col(0) / s;
  theta_ = wrap(theta_ + k(0) * y);
  bias_ += k(1) * y;
  const Eigen::Matrix2d I_KH = Eigen::Matrix2d::Identity() - k * Eigen::RowVector2d(1.0, 0.0);
  P_ = I_KH * P_ * I_KH.transpose() + k * r * k.transpose();
}

}  // namespace armtrack::arm
