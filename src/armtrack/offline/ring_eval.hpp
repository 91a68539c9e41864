// Scoring on the RING dataset's real recordings (io/ring_dataset.hpp): every upper_arm/forearm
// pair of the chain (seg2–seg3, seg3–seg4, seg4–seg5) and attachment (rigid, non-rigid) run
// through independent per-segment orientation filters (the baseline) and through arm::ArmTracker,
// scored against the optical orientations. `armtrack eval ring` is this function plus its table.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/arm/arm_tracker.hpp"
#include "armtrack/core/rotation.hpp"
#include "armtrack/io/ring_dataset.hpp"

namespace armtrack::offline {

/// One upper_arm/forearm pair of the chain: segment indices (0 = seg1) and the hinge axis in the
/// dataset's model (arm.xml: seg3 about x, seg4 about y, seg5 about z).
struct RingPair {
  int upper = 0, fore = 0;
  Vec3 hinge_axis = Vec3::UnitX();
  std::string name() const;
};
/// The three pairs the evaluation scores.
std::vector<RingPair> ring_pairs();

/// The pair as the project's inputs: the IMU samples (t = index / rate) and an arm.json for it
/// (rate, 0.2 m segments, a nominal mounting with x along the model's hinge axis, `start`).
struct RingPairRecording {
  std::vector<ImuSample> upper_arm, forearm;
  arm::ArmConfig config;
};
RingPairRecording ring_pair_recording(const io::RingImuStream& imu, const RingPair& pair,
                                      const std::string& start);

struct RingEvaluation {
  std::filesystem::path dir;                            ///< dataset folder (or one trial folder)
  std::vector<std::string> filters{"armtrack", "vqf"};  ///< baseline orientation filters (6-D)
  std::string start = "free-motion";                    ///< the tracker's start path
  double warmup_s = 10.0;                               ///< scoring starts after this, s
  /// Each recording starts this much later (its first samples dropped, the optical truth shifted
  /// to match), s: the calibration then sees another stretch of the trial's motion.
  double skip_s = 0.0;
  /// Optical time minus IMU time of the same instant, s (NaN: measured per stream with
  /// ring_time_offset). The same for every method: it aligns the reference, not the estimate.
  double time_offset_s = kNaN;
  arm::ArmTrackerParams params;       ///< tracker tuning
  std::filesystem::path convert_dir;  ///< if set: write each pair's CSVs here
};

struct RingScore {
  std::string trial, pair, attachment;  ///< attachment "rigid" or "nonrigid"
  std::string method;                   ///< a baseline filter's name + "-6d", or "tracker"
  /// RMS over t ≥ t0 of |angle of the forearm's rotation relative to the upper arm since t0,
  /// tracked| − |same, optical|, rad.
  double joint_rotation_rms = 0;
  /// RMS of the hinge-angle change error (signed twist about the joint's principal axis, constant
  /// offset removed), rad.
  double hinge_rms = 0;
  double t0 = 0;            ///< start of the scored span, s (warm-up, or calibration if later)
  bool calibrated = true;   ///< false: the tracker never became confident (not scored)
  double calibrated_t = 0;  ///< tracker: time tracking started, s
  double confidence = 0;    ///< tracker: calibration confidence at that time, 0..1
  double time_offset = 0;   ///< optical time − IMU time used for this stream, s
};

struct RingEvaluationResult {
  bool completed = false;
  std::vector<std::string> trials;
  std::vector<RingScore> scores;  ///< trial, pair, attachment, method
};

struct RingEvaluationHooks {
  std::function<void(const std::string& what)> progress;
  std::function<bool()> interrupted;
};

/// Relative-rotation scores of two series of upper-arm and forearm orientations (any frames,
/// constant per series; one per IMU sample at `rate_hz`) against the optical ones of the trial.
/// Samples before `t0` and optical frames with a segment unseen are skipped. IMU sample i is
/// compared with the optical orientation at i / rate_hz + `time_offset` s.
RingScore score_relative(const std::vector<Quat>& upper, const std::vector<Quat>& fore,
                         double rate_hz, const io::RingTrial& trial, const RingPair& pair,
                         double t0, double time_offset = 0.0);

/// The clock offset between an IMU stream and the optical frames (optical time − IMU time of the
/// same instant, s), independent of any estimator: the lag in [−max_s, max_s], to 1 ms, at which
/// each segment's rotation angle over 0.5-s spans, optical vs integrated gyro (both frame-free),
/// agree best in the least-squares sense over all segments.
double ring_time_offset(const io::RingImuStream& imu, const io::RingTrial& trial,
                        double max_s = 0.2);

/// Throws InputError for a missing folder or a bad trial, UsageError for an unknown filter.
RingEvaluationResult evaluate_ring(const RingEvaluation& eval,
                                   const RingEvaluationHooks& hooks = {});

}  // namespace armtrack::offline
