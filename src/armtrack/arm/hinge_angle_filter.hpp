// One-dimensional Kalman filter of a hinge's angle between two IMUs: predicted by the gyros
// (θ̇ = j2·ω2 − j1·ω1, exact for a hinge whatever the segments' orientations) with a state for
// the residual rate bias, corrected by the two segments' gravity directions whenever the hinge is
// not vertical (the hinge constraint of Laidig et al. 2017 reduced to its one free angle).
// Rates rad/s, angles rad, sensor frames; θ = 0 where the shortest rotation j2 → j1 relates them.
#pragma once

#include "armtrack/core/rotation.hpp"

namespace armtrack::arm {

struct HingeAngleFilterParams {
  double rate_hz = 100.0;
  /// Noise of θ̇ from the two gyros, rad/s/√Hz: above a gyro's white noise, for the error of the
  /// estimated axes times the rates about the other axes and a strap's give.
  double gyro_noise = 0.01;
  double bias_walk = 2e-4;  ///< random walk of the residual rate bias, rad/s/√s
  double bias_init = 0.01;  ///< σ of the residual rate bias at the start, rad/s
  /// σ of each segment's gravity direction, rad: the inclination error of a 6-D filter in motion
  /// (its errors are slow, so this is larger than its mean error).
  double gravity_sigma = 0.02;
  /// Use the gravity only when both projections on the plane ⊥ hinge are at least this long
  /// (the hinge at least asin of it away from the vertical).
  double min_horizontal = 0.25;
};

class HingeAngleFilter {
 public:
  HingeAngleFilter(const HingeAngleFilterParams& params, const Vec3& j1, const Vec3& j2);
  /// Starts at angle `theta` with σ `sigma`, rad.
  void init(double theta, double sigma);
  /// New (refined) axes: the angle becomes the one whose relative rotation is nearest the
  /// current one (the twist about the new j2), so the sensors' relative orientation stays
  /// continuous; the rate bias and the covariance are kept.
  void set_axes(const Vec3& j1, const Vec3& j2);
  /// One sample: bias-corrected rates and the unit up direction (earth z) in each sensor frame.
  void update(const Vec3& w1, const Vec3& w2, const Vec3& up1, const Vec3& up2);
  /// The hinge angle the two gravity directions give and its σ, rad; false when the hinge is too
  /// close to the vertical.
  bool gravity_angle(const Vec3& up1, const Vec3& up2, double* theta, double* sigma) const;

  double angle() const { return theta_; }
  double angle_sigma() const { return std::sqrt(P_(0, 0)); }
  double rate_bias() const { return bias_; }
  /// Sensor 2 → sensor 1 at the current angle, or at angle `theta`.
  Quat relative() const { return relative_at(theta_); }
  Quat relative_at(double theta) const;
  /// The hinge rate the gyros give, bias removed: j2·ω2 − j1·ω1 − b, rad/s.
  double rate(const Vec3& w1, const Vec3& w2) const { return j2_.dot(w2) - j1_.dot(w1) - bias_; }
  /// Mean normalised innovation squared of the gravity updates so far (1 for a consistent model),
  /// and how many there were.
  double mean_nis() const { return nis_count_ > 0 ? nis_sum_ / nis_count_ : 0.0; }
  long gravity_updates() const { return nis_count_; }

 private:
  HingeAngleFilterParams p_;
  Vec3 j1_, j2_;
  Quat r0_;  // sensor 2 → sensor 1 at θ = 0 (shortest rotation j2 → j1)
  double dt_;
  double theta_ = 0, bias_ = 0;
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Identity();
  double nis_sum_ = 0;
  long nis_count_ = 0;
};

}  // namespace armtrack::arm
