// Error-state Kalman filter on a two-segment arm (upper arm, forearm), shoulder fixed or with a
// given acceleration (set_shoulder); SI units,
// orientations sensor → body, mountings sensor → segment. See docs/arm.md, 'How it works' (step 3).
#pragma once

#include <Eigen/Core>
#include <array>

#include "armtrack/core/rotation.hpp"
#include "armtrack/core/sample.hpp"

namespace armtrack::arm {

/// Noise model of the filter. Defaults model the thesis' ADIS16350 (Tables 4.6, 4.9) on a real arm.
struct TwoSegmentEkfParams {
  double rate_hz = kDefaultRateHz;  ///< sample rate, Hz
  double gyro_noise = 0.002;        ///< gyro white noise density, rad/s/√Hz (0.115 °/√s)
  double acc_noise = 0.0006;      ///< accelerometer white noise density, m/s²/√Hz (3 mm/s/√s)
  double gyro_bias_walk = 2e-5;   ///< gyro bias random walk, rad/s/√s
  double gyro_scale_walk = 1e-6;  ///< gyro scale-factor random walk, 1/√s (slow thermal change)
  double acc_bias_walk = 2e-4;    ///< accelerometer bias random walk, m/s²/√s
  double acc_scale_walk = 1e-6;   ///< accelerometer scale-factor random walk, 1/√s
  /// Accelerometer model error: σ added per m/s² of predicted kinematic acceleration (lever arm
  /// and soft-tissue uncertainty), and a floor for vibration and model mismatch, m/s².
  double acc_model_rel = 0.15;
  double acc_model_floor = 0.05;
  double hinge_sigma = 0.01;  ///< σ of the hinge constraint (hinge ⊥ forearm axis), rad
  /// Hold the orientation at samples flagged as rest (the caller's rest flag must be centred,
  /// i.e. quiet on both sides of the sample; ArmTracker's is).
  bool hold_at_rest = true;
  double alpha_sigma = 0.4;        ///< noise of the supplied angular acceleration, rad/s²
  double rest_rate_sigma = 0.003;  ///< residual motion at rest (tremor), rad/s
};

struct TwoSegmentEkfInit {
  std::array<Quat, 2> mounting;         ///< sensor → segment (v_seg = M v_sensor)
  std::array<Vec3, 2> gyro_bias;        ///< rad/s
  std::array<Vec3, 2> sensor_position;  ///< segment frame, relative to the proximal joint, m
  std::array<double, 2> sensor_position_sigma{{0.03, 0.03}};  ///< m
  std::array<double, 2> length{{0.3, 0.33}};  ///< upper arm: shoulder→elbow; forearm: elbow→hook
  double tilt_sigma = 0.05;        ///< rad, N-pose tilt (accelerometer bias in the gravity)
  double heading_sigma = 0.05;     ///< rad, calibrated hinge/forward axes
  double gyro_bias_sigma = 0.003;  ///< rad/s
  double acc_bias_sigma = 0.5;     ///< m/s²
  double gyro_scale_sigma = 0.01;  ///< gyro scale-factor error per axis, − (1 %)
  /// Accelerometer scale-factor error per axis, − (1 %; 0: not estimated). Left out, an error of
  /// 1 % on one axis tilts what the filter takes for gravity and turns the mountings by 1–2°.
  double acc_scale_sigma = 0.01;
  /// Start from these sensor → body orientations instead of the N-pose (free-motion start):
  /// orientation errors σ tilt_sigma (x, y) and heading_sigma (z), mounting errors σ
  /// mounting_sigma about the segment's x, y, z, uncorrelated.
  bool given_orientation = false;
  std::array<Quat, 2> orientation{Quat::Identity(), Quat::Identity()};
  std::array<Vec3, 2> mounting_sigma{Vec3::Constant(0.05), Vec3::Constant(0.05)};  ///< rad
};

class TwoSegmentEkf {
 public:
  static constexpr int kN = 42;
  using Mat = Eigen::Matrix<double, kN, kN>;
  /// Error-state blocks, 3 per segment: orientation, gyro bias, accelerometer bias, mounting,
  /// sensor position, gyro scale, accelerometer scale.
  enum : int { kTheta = 0, kBg = 6, kBa = 12, kM = 18, kP = 24, kS = 30, kSa = 36 };
  static constexpr int kUpperArm = 0;
  static constexpr int kForearm = 1;

  explicit TwoSegmentEkf(const TwoSegmentEkfParams& params);
  /// Starts in the N-pose (sensor → body = mounting), or at init.orientation if given.
  void init(const TwoSegmentEkfInit& init);

  /// One sample of both IMUs (gyro rad/s, specific force m/s², sensor frames, temperature
  /// compensated), their angular accelerations (sensor frames, rad/s²) and whether both are at
  /// rest. The orientation is integrated with the mean of this and the previous gyro sample.
  void update(const std::array<Vec3, 2>& gyr, const std::array<Vec3, 2>& acc,
              const std::array<Vec3, 2>& alpha, bool rest, bool use_acc = true);

  /// Segment → body at the latest sample.
  Quat segment(int s) const;
  /// Sensor → body at the latest sample.
  Quat sensor(int s) const { return C_[s]; }
  Vec3 gyro_bias(int s) const { return bg_[s]; }
  /// Gyro scale-factor errors per sensor axis (measured = (1 + s) · true + bias), −.
  Vec3 gyro_scale(int s) const { return sg_[s]; }
  /// Angular rate from a raw gyro sample with the current bias and scale corrections, rad/s.
  Vec3 corrected_rate(int s, const Vec3& gyr) const {
    return (gyr - bg_[s]).cwiseQuotient(Vec3::Ones() + sg_[s]);
  }
  /// The gyro sample (raw, rad/s) of the latest update, sensor frame.
  Vec3 last_gyro(int s) const { return prev_gyr_[s]; }
  Vec3 acc_bias(int s) const { return ba_[s]; }
  /// Accelerometer scale-factor errors per sensor axis (measured = (1 + s) · true + bias), −.
  Vec3 acc_scale(int s) const { return sa_[s]; }
  Quat mounting(int s) const { return m_[s]; }
  Vec3 sensor_position(int s) const { return p_[s]; }
  double length(int s) const { return len_[s]; }
  const Mat& covariance() const { return P_; }

  // Moving trunk (docs/arm.md, 'Moving trunk'): the shoulder's acceleration enters both
  // accelerometer models; what is not known of it is a disturbance common to both sensors.
  /// The shoulder's acceleration (body frame, m/s²) the following updates add to both
  /// accelerometer models, and the σ per axis of its unknown part, m/s² (0, 0: fixed shoulder).
  void set_shoulder(const Vec3& acc, double sigma) {
    shoulder_acc_ = acc;
    shoulder_sigma_ = sigma;
  }
  /// The product of the two accelerometers' body-frame innovations at the latest update,
  /// (m/s²)² summed over the axes: its mean is |e|² for an unmodelled acceleration e common to
  /// both sensors (the shoulder's) and 0 for an error of one sensor alone (a slipped strap, which
  /// must stay visible to the slip watch); and the model's σ² per axis of their mean.
  double common_residual_product() const { return common_product_; }
  double common_residual_var() const { return common_residual_var_; }
  /// Normalised innovations of the latest update, before the outlier gate: per segment, the
  /// accelerometer's yᵀS⁻¹y (its own 3×3 block of S; χ² with 3 degrees of freedom when the model
  /// holds). What the strap-slip watch reads.
  struct Innovation {
    std::array<double, 2> acc{{0.0, 0.0}};
  };
  const Innovation& innovation() const { return innovation_; }
  /// A strap slip of segment `s`'s sensor by an unknown rotation (σ `sigma` rad about each axis):
  /// the sensor's orientation and its mounting turn together (the segment does not move), so
  /// both errors grow by the same rotation, correlated as at the N-pose; the motion after the
  /// slip re-estimates them.
  void reopen_mounting(int s, double sigma);

 private:
  void propagate(const std::array<Vec3, 2>& rate, bool hold);
  void update_acc(const std::array<Vec3, 2>& gyr, const std::array<Vec3, 2>& alpha,
                  const std::array<Vec3, 2>& acc);
  void update_hinge();
  void update_rest(const std::array<Vec3, 2>& gyr);
  template <int M>
  void correct(const Eigen::Matrix<double, M, 1>& innovation, const Eigen::Matrix<double, M, kN>& H,
               const Eigen::Matrix<double, M, M>& R, double* nis_per_3 = nullptr);
  void inject(const Eigen::Matrix<double, kN, 1>& dx);

  TwoSegmentEkfParams p;
  double dt_;
  std::array<Quat, 2> C_{};  // sensor → body
  std::array<Vec3, 2> bg_{}, ba_{}, p_{}, sg_{}, sa_{};
  std::array<Quat, 2> m_{};
  std::array<double, 2> len_{};
  Mat P_;
  std::array<Vec3, 2> prev_gyr_{};
  bool started_ = false;
  bool acc_scale_on_ = true;
  Vec3 shoulder_acc_ = Vec3::Zero();
  double shoulder_sigma_ = 0.0;
  double common_product_ = 0.0;
  double common_residual_var_ = 0.0;
  Innovation innovation_;
};

}  // namespace armtrack::arm
