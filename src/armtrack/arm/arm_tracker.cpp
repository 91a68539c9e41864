#include "armtrack/arm/arm_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <vector>

#include "armtrack/arm/free_motion_elbow.hpp"

#include "armtrack/arm/hook_opening.hpp"
#include "armtrack/arm/joint_angles.hpp"
#include "armtrack/arm/moving_trunk.hpp"
#include "armtrack/arm/rest_detector.hpp"
#include "armtrack/arm/start_calibration.hpp"
#include "armtrack/arm/two_segment_ekf.hpp"

namespace armtrack::arm {
namespace {

/// Half-width of the centred derivative that gives the filter each sample's angular
/// acceleration, samples: ±3 (wider smooths more but delays the pose more), or the
/// flexion-pronation free-motion start's own (ElbowFreeMotionParams::alpha_half_width).
constexpr int kAlphaHalf = 3;

/// The least-squares slope's half-width on this path, samples (at most the feed's delay, so that
/// the samples after the one processed are there and the pose is not delayed further).
int alpha_half_width(const ArmConfig& c, const ArmTrackerParams& p) {
  if (c.start != "free-motion" || c.elbow != "flexion-pronation") return kAlphaHalf;
  const auto delay = static_cast<int>(std::round(0.5 * p.rest_window_s * c.rate_hz));
  return std::clamp(p.free_motion_elbow.alpha_half_width, 1, std::max(1, delay));
}

/// Σ j² over j = −m … m, the denominator of that least-squares slope.
double alpha_sum_j2(int m) {
  return m * (m + 1) * (2 * m + 1) / 3.0;
}
/// 1σ of a sensor position from arm.json ("sensor_position_m" measured to the centimetre), m.
constexpr double kSensorPositionSigmaMeasured = 0.02;
/// 1σ of the default position (half-way down the bone, 4 cm off it, a guess) when arm.json gives
/// none, m.
constexpr double kSensorPositionSigmaDefaultUpperArm = 0.06;
constexpr double kSensorPositionSigmaDefaultForearm = 0.08;
/// g of the accelerometer-bias → N-pose tilt conversion (σ_tilt = σ_bias / g), m/s²; rounded,
/// the value the filter was tuned with.
constexpr double kTiltGravity = 9.81;
/// Floor of the N-pose tilt σ, rad, for an accelerometer with (nearly) no bias uncertainty.
constexpr double kTiltSigmaMin = 0.01;

/// exp of a rotation vector as quat_from_rotvec, by the cos/sinc series below 0.2 rad (one
/// sample's turn; truncation < 1e-16) — the pose prediction takes 2 × 24 of these per sample.
Quat small_rotation(const Vec3& rv) {
  const double a2 = rv.squaredNorm();
  if (a2 >= 0.04) return quat_from_rotvec(rv);
  const double x2 = 0.25 * a2;  // (angle / 2)²
  const double c = 1 - x2 / 2 * (1 - x2 / 12 * (1 - x2 / 30 * (1 - x2 / 56 * (1 - x2 / 90))));
  const double k = 0.5 * (1 - x2 / 6 * (1 - x2 / 20 * (1 - x2 / 42 * (1 - x2 / 72 * (1 - x2 / 110)))));
  return Quat(c, k * rv.x(), k * rv.y(), k * rv.z());
}

TwoSegmentEkfParams ekf_params(const ArmConfig& c, const ArmTrackerParams& p) {
  TwoSegmentEkfParams e = p.ekf;
  e.rate_hz = c.rate_hz;
  // The centred derivative over ±m samples averages the white gyro noise:
  // σ_α = σ_ω/(√(Σ j²)·Δt) (√28 for ±3).
  e.alpha_sigma = p.ekf.gyro_noise * std::sqrt(c.rate_hz) * c.rate_hz /
                  std::sqrt(alpha_sum_j2(alpha_half_width(c, p)));
  return e;
}

}  // namespace

struct ArmTracker::Impl {
  Impl(const ArmConfig& c, const ArmTrackerParams& p)
      : config(c),
        params(p),
        calibrator(c, p),
        ekf(ekf_params(c, p)),
        rest{RestDetector(tracking_rest_params(p), c.rate_hz),
             RestDetector(tracking_rest_params(p), c.rate_hz)},
        // Half a rest window: the rest flag of the sample fed is then centred on it.
        delay(static_cast<std::size_t>(std::round(0.5 * p.rest_window_s * c.rate_hz))),
        alpha_half(alpha_half_width(c, p)),
        hook(HookOpeningParams{.hook_per_cable = c.hook_per_cable}, c.rate_hz),
        trunk(c, delay),
        slip(p.slip, c.rate_hz) {
    if (c.start == "free-motion" && c.elbow == "flexion-pronation")
      elbow_free = std::make_unique<ElbowFreeMotionCalibrator>(c, p.free_motion_elbow);
    else if (c.start == "free-motion")
      free = std::make_unique<FreeMotionTracker>(c, p.free_motion);
    reset_pose();
  }

  void reset_pose() {
    pose = ArmPose{};
    pose.elbow = Vec3(0, 0, -config.upper_arm.length_m);
    pose.hook = Vec3(0, 0, -config.upper_arm.length_m - config.forearm.length_m);
    if (free || elbow_free) pose.calibration = CalibrationState::kCalibrating;
  }

  TwoSegmentEkfInit ekf_init(const CalibrationResult& r) const {
    TwoSegmentEkfInit in;
    in.mounting = {Quat(r.upper_arm_mounting), Quat(r.forearm_mounting)};
    in.gyro_bias = {r.upper_arm_gyro_bias, r.forearm_gyro_bias};
    in.sensor_position = {config.upper_arm.sensor_position_m, config.forearm.sensor_position_m};
    in.sensor_position_sigma = {
        config.upper_arm.has_sensor_position ? kSensorPositionSigmaMeasured
                                             : kSensorPositionSigmaDefaultUpperArm,
        config.forearm.has_sensor_position ? kSensorPositionSigmaMeasured
                                           : kSensorPositionSigmaDefaultForearm};
    in.length = {config.upper_arm.length_m, config.forearm.length_m};
    in.tilt_sigma = std::max(kTiltSigmaMin, params.acc_bias_init / kTiltGravity);
    in.heading_sigma = params.mounting_heading_init;
    in.gyro_bias_sigma = params.gyro_bias_init;
    in.acc_bias_sigma = params.acc_bias_init;
    in.gyro_scale_sigma = params.gyro_scale_init;
    in.acc_scale_sigma = 0.0;  // estimated on the free-motion start only (ArmTrackerParams)
    return in;
  }

  void start_tracking() {
    const CalibrationResult& r = calibrator.result();
    ekf.init(ekf_init(r));
    for (auto& d : rest) d.reset();
    delayed.clear();
    // Replay the start protocol from the N-pose: the filter then enters tracking with the biases
    // and mountings refined by the calibration movements.
    const auto& buf = calibrator.buffer();
    for (std::size_t i = calibrator.npose_begin(); i < buf.size(); ++i) step(buf[i], false);
    trunk.start();
    calibration = r;
    calibration.t_end = pose.t;
    calibration.confidence = 1.0;
    start_slip_watch();
  }

  /// Tracking has begun (after the scripted start or the flexion-pronation free-motion start):
  /// the strap-slip watch starts from here.
  void start_slip_watch() {
    slip.reset();
    watch_slip = params.slip.enabled;
    watch_fed = fed;
  }

  /// The slip watch's look-back: a snapshot of the filter every snapshot_s and the samples
  /// stepped since the oldest one (kept over StrapSlipParams::lookback_s).
  void keep_for_replay(const TwoImuSample& s) {
    const auto period = std::lround(params.slip.snapshot_s * config.rate_hz);
    if (snapshots.empty() || stepped - snapshots.back().stepped >= period) {
      snapshots.push_back(Snapshot{ekf, rest, delayed, fed_gyr, fed, stepped});
      const auto keep =
          static_cast<std::size_t>(std::ceil(params.slip.lookback_s / params.slip.snapshot_s)) + 1;
      while (snapshots.size() > keep) snapshots.pop_front();
    }
    if (history.empty()) history_begin = stepped;
    history.push_back(s);
    while (history_begin < snapshots.front().stepped) {
      history.pop_front();
      ++history_begin;
    }
  }

  /// The scripted start's strap-slip watch, after each filter update while tracking. On a slip
  /// the filter goes back to a state from before the slip's onset, the slipped sensor's mounting
  /// is re-opened at the onset and the samples since are replayed: what the filter did with the
  /// slipped samples before the watch saw it is undone.
  void watch_for_slip(const std::array<Vec3, 2>& gyr) {
    const double r = params.slip.motion_rate;
    const bool informative =
        ekf.corrected_rate(0, gyr[0]).norm() > r || ekf.corrected_rate(1, gyr[1]).norm() > r;
    const int s = slip.update(ekf.innovation(), informative);
    if (s < 0) return;
    slipped = s;
    slip_sigma_before = mounting_sigma(s);
    const long onset = watch_fed + slip.onset();
    reopen_at = onset - std::lround(params.slip.onset_lead_s * config.rate_hz);
    // The newest snapshot taken before the re-opening, then the samples since, again.
    std::size_t i = snapshots.size();
    while (i > 0 && snapshots[i - 1].fed > reopen_at) --i;
    const Snapshot& back = snapshots[i > 0 ? i - 1 : 0];
    reopen_at = std::max(reopen_at, back.fed);  // an onset older than the look-back: its start
    ekf = back.ekf;
    rest = back.rest;
    delayed = back.delayed;
    fed_gyr = back.fed_gyr;
    fed = back.fed;
    stepped = back.stepped;
    watch_slip = false;
    const std::size_t first = static_cast<std::size_t>(back.stepped - history_begin);
    // Not live: the torso samples of those instants are gone (with a torso IMU the replayed
    // seconds see the shoulder's acceleration as the disturbance only).
    for (std::size_t k = first; k < history.size(); ++k) step(history[k], false);
    watch_slip = true;
    reopen_at = -1;
    snapshots.clear();
  }

  /// 1σ of segment s's mounting about its x and y axes (those the hook tip depends on), rad.
  double mounting_sigma(int s) const {
    const int m = TwoSegmentEkf::kM + 3 * s;
    return std::sqrt(0.5 * ekf.covariance().block<2, 2>(m, m).trace());
  }

  /// 1 once calibrated; after a slip 0, back to 1 as the re-opened mounting's σ returns to its
  /// value before the slip and the watch has settled again (StrapSlipMonitor::settled()).
  double scripted_confidence() const {
    if (slipped < 0) return 1.0;
    const double now = mounting_sigma(slipped), open = params.slip.reopen_sigma;
    return std::min(slip.settled(),
                    std::clamp((open - now) / std::max(open - slip_sigma_before, 1e-9), 0.0, 1.0));
  }

  /// The free-motion start of an anatomical elbow: the two-segment filter starts from the
  /// calibrator's orientations some seconds back and replays to the present, at most
  /// `replay_per_sample` samples per sample pair (0: at once); tracking starts when it is there.
  void start_tracking_elbow_free() {
    calibration = elbow_free->result();
    TwoSegmentEkfInit in = ekf_init(calibration);
    in.given_orientation = true;
    in.orientation = elbow_free->replay_orientation();
    in.mounting_sigma = elbow_free->mounting_sigma();
    in.acc_scale_sigma = params.acc_scale_init;
    ekf.init(in);
    for (auto& d : rest) d.reset();
    delayed.clear();
    catch_up = elbow_free->take_replay();
    catch_up_next = 0;
    replay_end = catch_up.size();
  }

  /// Feeds the replay on; true once it has reached the present sample.
  bool catch_up_elbow_free() {
    const std::size_t k = params.free_motion_elbow.replay_per_sample;
    const std::size_t end = k == 0 ? catch_up.size() : std::min(catch_up.size(), catch_up_next + k);
    // Not live: no torso sample of the same instant (the free-motion paths assume a fixed
    // shoulder, docs/arm.md 'Moving trunk').
    // The replayed samples correct with the accelerometers at every replay_acc_every-th only;
    // those that arrived during the replay at every one, as live samples are.
    const std::size_t every = std::max<std::size_t>(1, params.free_motion_elbow.replay_acc_every);
    while (catch_up_next < end) {
      const std::size_t acc_every = catch_up_next < replay_end ? every : 1;
      step(catch_up[catch_up_next++], false, acc_every);
    }
    if (catch_up_next < catch_up.size()) return false;
    catch_up.clear();
    catch_up.shrink_to_fit();
    calibration.t_end = pose.t;
    start_slip_watch();
    return true;
  }

  /// The free-motion start: no protocol, tracking once the hinge is known (free_motion_tracker).
  const ArmPose& update_free_motion(const TwoImuSample& s) {
    free->update(s.gyr, s.acc);
    pose.at_rest = free->at_rest();
    if (!free->tracking()) {
      // Also after a detected strap slip: the mountings are being re-estimated.
      pose.calibration = CalibrationState::kCalibrating;
      pose.calibration_progress = pose.calibration_confidence = free->confidence();
      return pose;
    }
    if (free_calibrations != free->calibrations()) {
      free_calibrations = free->calibrations();
      const FreeMotionCalibration& c = free->calibration();
      calibration.done = true;
      calibration.upper_arm_gyro_bias = free->gyro_bias(0);
      calibration.forearm_gyro_bias = free->gyro_bias(1);
      calibration.t_end = pose.t;
      calibration.confidence = c.confidence;
    }
    // The mountings also change when the axes are refined while tracking.
    calibration.upper_arm_mounting = free->calibration().upper_arm_mounting;
    calibration.forearm_mounting = free->calibration().forearm_mounting;
    pose.calibration = CalibrationState::kTracking;
    pose.calibration_progress = 1.0;
    pose.calibration_confidence = calibration.confidence;
    set_segments(free->segment(0), free->segment(1));
    return pose;
  }

  void set_segments(const Quat& upper_arm, const Quat& forearm) {
    pose.upper_arm = upper_arm;
    pose.forearm = forearm;
    pose.elbow = pose.upper_arm * Vec3(0, 0, -config.upper_arm.length_m);
    pose.hook = pose.elbow + pose.forearm * Vec3(0, 0, -config.forearm.length_m);
    pose.joints = joint_angles(pose.upper_arm, pose.forearm);
  }

  /// Feeds the filter with a delay of half a rest window, so that a sample is called "at rest"
  /// only when the samples on both sides of it are quiet (the slow first samples of a movement
  /// never reach the gyro-bias update as if they were rest), and so that its angular
  /// acceleration is a centred derivative. The reported orientation is the filter's, turned
  /// forward through the delayed samples by their (bias-corrected) gyro.
  /// `acc_every`: the filter update this call makes uses the accelerometers only if the updates
  /// made so far are a multiple of it.
  void step(const TwoImuSample& s, bool live, std::size_t acc_every = 1) {
    if (watch_slip) keep_for_replay(s);
    ++stepped;
    bool quiet = true;
    for (int k = 0; k < 2; ++k) quiet &= rest[k].update(s.gyr[k] - ekf.gyro_bias(k), s.acc[k]);
    delayed.push_back(s);
    if (delayed.size() > delay) {
      // The sample to process sits at index i0 = size − 1 − delay; its neighbours ±m are here
      // (the older ones kept in `history`).
      const std::size_t i0 = delayed.size() - 1 - delay;
      std::array<Vec3, 2> alpha;
      for (int k = 0; k < 2; ++k) {
        Vec3 num = Vec3::Zero();
        double den = 0.0;
        for (int j = -alpha_half; j <= alpha_half; ++j) {
          const long idx = static_cast<long>(i0) + j;
          if (idx < 0 || idx >= static_cast<long>(delayed.size())) continue;
          num += j * delayed[static_cast<std::size_t>(idx)].gyr[k];
          den += j * j;
        }
        alpha[k] = den > 0 ? Vec3(num / (den / config.rate_hz)) : Vec3::Zero();
      }
      trunk.before_update(ekf, live, delayed[i0].gyr[0], alpha[0], delayed[i0].acc[0]);
      if (fed == reopen_at) ekf.reopen_mounting(slipped, params.slip.reopen_sigma);
      ekf.update(delayed[i0].gyr, delayed[i0].acc, alpha, quiet, fed % acc_every == 0);
      trunk.after_update(ekf);
      fed_gyr = delayed[i0].gyr;
      ++fed;
      if (watch_slip) watch_for_slip(fed_gyr);
      while (delayed.size() > delay + static_cast<std::size_t>(alpha_half)) delayed.pop_front();
    }
    pose.at_rest = quiet;
  }

  /// Samples in `delayed` after the one the filter processed last.
  std::size_t pending() const { return delayed.size() > delay ? delay : delayed.size(); }

  Quat predicted_sensor(int k) const {
    Quat q = ekf.sensor(k);
    const double dt = 1.0 / config.rate_hz;
    const std::size_t first = delayed.size() - pending();
    for (std::size_t i = first; i < delayed.size(); ++i) {
      const Vec3 prev = i == first ? fed_gyr[k] : delayed[i - 1].gyr[k];
      const Vec3 w = ekf.corrected_rate(k, 0.5 * (prev + delayed[i].gyr[k]));
      q = q * small_rotation(w * dt);
    }
    return q.normalized();
  }

  const ArmPose& update(const ImuSample& ua, const ImuSample& fa, double cable_mm,
                        const ImuSample* torso) {
    if (trunk.has_torso()) {
      ImuSample c;
      if (torso) {
        c = *torso;
        calib::apply(config.torso_sensor, c);
      }
      trunk.add_torso(torso ? &c : nullptr);
    }
    TwoImuSample s;
    const SensorConfig* sc[2] = {&config.upper_arm_sensor, &config.forearm_sensor};
    const ImuSample* in[2] = {&ua, &fa};
    for (int k = 0; k < 2; ++k) {
      ImuSample c = *in[k];
      calib::apply(*sc[k], c);
      s.gyr[k] = c.gyr;
      s.acc[k] = c.acc;
    }
    pose.t = fa.t;
    if (!std::isfinite(cable_mm)) cable_mm = std::isfinite(fa.cable_mm) ? fa.cable_mm : ua.cable_mm;
    pose.hook_open_mm = hook.update(cable_mm);
    if (free) return update_free_motion(s);

    if (elbow_free) {
      if (pose.calibration != CalibrationState::kTracking) {
        if (!elbow_free->result().done) {
          if (!elbow_free->update(s)) {
            pose.at_rest = elbow_free->at_rest();
            pose.calibration_progress = pose.calibration_confidence = elbow_free->confidence();
            return pose;
          }
          start_tracking_elbow_free();
        } else {
          catch_up.push_back(s);
        }
        if (!catch_up_elbow_free()) {
          // Confident; the filter is replaying the last seconds (progress: how far it is).
          pose.calibration_progress = pose.calibration_confidence =
              std::min(0.99, static_cast<double>(catch_up_next) /
                                 static_cast<double>(catch_up.size()));
          return pose;
        }
        pose.calibration = CalibrationState::kTracking;
        pose.calibration_progress = 1.0;
      } else {
        step(s, true);
      }
      pose.calibration_confidence = calibration.confidence;
    } else {
      if (!calibrate_or_step(
              calibrator, s, pose, [&] { start_tracking(); },
              [&](const TwoImuSample& x) { step(x, true); }))
        return pose;
      pose.calibration_confidence = scripted_confidence();
    }
    // With a torso IMU the pose is relative to the trunk (body → trunk; identity without one).
    const Quat to_trunk = trunk.trunk_to_body().conjugate();
    set_segments((to_trunk * predicted_sensor(0) * ekf.mounting(0).conjugate()).normalized(),
                 (to_trunk * predicted_sensor(1) * ekf.mounting(1).conjugate()).normalized());
    return pose;
  }

  ArmConfig config;
  ArmTrackerParams params;
  StartProtocolCalibrator calibrator;
  TwoSegmentEkf ekf;
  std::array<RestDetector, 2> rest;
  std::deque<TwoImuSample> delayed;  // the last delay + alpha_half samples
  std::size_t delay;
  int alpha_half;  // samples each side of the angular acceleration's slope
  std::array<Vec3, 2> fed_gyr{};
  HookOpening hook;
  ArmPose pose;
  CalibrationResult calibration;
  std::unique_ptr<FreeMotionTracker> free;  // the free-motion start of a hinge, else nullptr
  std::unique_ptr<ElbowFreeMotionCalibrator> elbow_free;  // free motion, flexion-pronation
  std::vector<TwoImuSample> catch_up;  // its replay, then the samples that came during it
  std::size_t catch_up_next = 0;       // the next of them to feed
  std::size_t replay_end = 0;          // catch_up's samples before it: the replay's
  int free_calibrations = 0;                // free->calibrations() already copied
  MovingTrunk trunk;  // torso IMU / shoulder acceleration (docs/arm.md, 'Moving trunk')
  StrapSlipMonitor slip;                    // the scripted start's strap-slip watch
  bool watch_slip = false;                  // tracking after the scripted start
  int slipped = -1;                         // segment of the latest slip, −1: none
  double slip_sigma_before = 0;             // its mounting σ before the slip, rad
  long fed = 0, stepped = 0;                // filter updates and samples stepped so far
  long watch_fed = 0;                       // `fed` when the watch started
  long reopen_at = -1;  // replaying a slip: re-open the mounting before this update
  struct Snapshot {
    TwoSegmentEkf ekf;
    std::array<RestDetector, 2> rest;
    std::deque<TwoImuSample> delayed;
    std::array<Vec3, 2> fed_gyr;
    long fed, stepped;
  };
  std::deque<Snapshot> snapshots;    // the slip watch's look-back, oldest first
  std::deque<TwoImuSample> history;  // samples stepped since snapshots.front()
  long history_begin = 0;            // `stepped` of history.front()
};

ArmTracker::ArmTracker(const ArmConfig& config, const ArmTrackerParams& params)
    : impl_(std::make_unique<Impl>(config, params)) {}
ArmTracker::~ArmTracker() = default;
ArmTracker::ArmTracker(ArmTracker&&) noexcept = default;
ArmTracker& ArmTracker::operator=(ArmTracker&&) noexcept = default;

const ArmPose& ArmTracker::update(const ImuSample& upper_arm, const ImuSample& forearm,
                                  double cable_mm, const ImuSample* torso) {
  return impl_->update(upper_arm, forearm, cable_mm, torso);
}
const MovingTrunk& ArmTracker::trunk() const {
  return impl_->trunk;
}
const ArmPose& ArmTracker::pose() const {
  return impl_->pose;
}
const CalibrationResult& ArmTracker::calibration() const {
  return impl_->calibration;
}
Vec3 ArmTracker::gyro_bias_upper_arm() const {
  return impl_->free ? impl_->free->gyro_bias(0) : impl_->ekf.gyro_bias(0);
}
Vec3 ArmTracker::gyro_bias_forearm() const {
  return impl_->free ? impl_->free->gyro_bias(1) : impl_->ekf.gyro_bias(1);
}
const FreeMotionTracker* ArmTracker::free_motion() const {
  return impl_->free.get();
}
const ElbowFreeMotionCalibrator* ArmTracker::free_motion_elbow() const {
  return impl_->elbow_free.get();
}
int ArmTracker::slips() const {
  return impl_->free ? impl_->free->slips() : impl_->slip.slips();
}
const StrapSlipMonitor& ArmTracker::slip_monitor() const {
  return impl_->slip;
}
Eigen::Matrix3d ArmTracker::mounting(int s) const {
  return impl_->ekf.mounting(s).toRotationMatrix();
}
Vec3 ArmTracker::acc_bias_upper_arm() const {
  return impl_->ekf.acc_bias(0);
}
Vec3 ArmTracker::acc_bias_forearm() const {
  return impl_->ekf.acc_bias(1);
}
Vec3 ArmTracker::gyro_scale_upper_arm() const {
  return impl_->ekf.gyro_scale(0);
}
Vec3 ArmTracker::gyro_scale_forearm() const {
  return impl_->ekf.gyro_scale(1);
}
Vec3 ArmTracker::acc_scale(int segment) const {
  return impl_->ekf.acc_scale(segment);
}
void ArmTracker::reset() {
  const ArmConfig c = impl_->config;
  const ArmTrackerParams p = impl_->params;
  impl_ = std::make_unique<Impl>(c, p);
}

}  // namespace armtrack::arm
