// The deterministic exercise engine: runs a training plan on the ArmPose stream, live or offline.
// Time ArmPose::t (s), positions body frame (m). See docs/training.md, 'Session flow'.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/train/events.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/trial.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::train {

enum class EngineStatus : std::uint8_t {
  kWaitingCalibration,  ///< before the first calibrated pose, or tracking lost
  kResting,             ///< the rest between trials
  kWaitingStart,        ///< the next trial waits for its start condition (kStartHoldS)
  kInTrial,
  kDone,    ///< the plan is complete (or finish() was called)
  kPaused,  ///< pause(): nothing runs until resume()
};
std::string_view status_name(EngineStatus status);

/// Hook opening at or below which the hook counts as closed (open-to-width start), mm.
inline constexpr double kClosedHookMm = 2.0;
/// A trial starts once its start condition (hook tip in the start zone, hook closed) has held
/// this long without a break, s — the patient is settled, not passing through.
inline constexpr double kStartHoldS = 0.5;

class TrainingEngine {
 public:
  /// Throws InputError if the plan asks for something the workspace cannot do (a shoulder
  /// range-of-motion movement in table-top mode).
  TrainingEngine(TrainingPlan plan, Workspace workspace, std::uint64_t seed = 1);
  ~TrainingEngine();
  TrainingEngine(const TrainingEngine&) = delete;
  TrainingEngine& operator=(const TrainingEngine&) = delete;

  /// One pose. Returns this pose's events (valid until the next call). Poses before the start
  /// protocol completes (calibration != kTracking) only wait; losing tracking aborts the running
  /// trial, which is repeated once tracking is back.
  const std::vector<TrialEvent>& update(const arm::ArmPose& pose);
  /// Stops the session at the last pose: aborts a running trial and reports session_end.
  const std::vector<TrialEvent>& finish();
  /// The patient's controls (the viewer's big buttons); each returns its events (valid until the
  /// next call) and does nothing when the session is done.
  /// Pause: a running trial ends as aborted (not counted, repeated with new targets after the
  /// pause, as after lost tracking); no rest, start or time limit runs until resume().
  const std::vector<TrialEvent>& pause();
  /// Ends a pause: a fresh rest (once tracking), then the next trial as usual.
  const std::vector<TrialEvent>& resume();
  /// Next: a running trial (or one waiting for its start condition, which starts and ends at
  /// once) ends as skipped — one of its entry's repetitions, not counted by the adaptive rule;
  /// during a rest, the rest ends now. Nothing while paused or waiting for calibration.
  const std::vector<TrialEvent>& skip();

  EngineStatus status() const { return status_; }
  bool done() const { return status_ == EngineStatus::kDone; }
  bool paused() const { return status_ == EngineStatus::kPaused; }
  /// Every trial that ended, in order (aborted ones included, outcome kAborted).
  const std::vector<TrialResult>& results() const { return results_; }
  SessionSummary summary() const;

  /// The running trial's geometry, or the next trial's while resting / waiting for its start
  /// (nullptr before the session and when done).
  const TrialGeometry* geometry() const;
  /// Objects to draw now (a held one at the hook tip).
  const std::vector<ObjectState>& objects() const;
  Phase phase() const;
  /// Number of the running or next trial (1-based; 0 before the session).
  int trial_number() const;
  /// Level of the current plan entry.
  int level() const { return level_; }
  /// For a viewer, each frame: status, trial, exercise, level, phase, time left, score, objects.
  nlohmann::json state_json() const;

  const TrainingPlan& plan() const { return plan_; }
  const Workspace& workspace() const { return workspace_; }
  std::uint64_t seed() const { return seed_; }

 private:
  void begin_session(const arm::ArmPose& pose);
  void prepare_next(double t);
  bool at_start(const arm::ArmPose& pose) const;
  void start_trial(const arm::ArmPose& pose);
  void end_trial(bool prepare);
  void adapt(bool success, double t);
  void end_session(double t);

  TrainingPlan plan_;
  Workspace workspace_;
  std::uint64_t seed_;
  EngineStatus status_ = EngineStatus::kWaitingCalibration;
  bool started_ = false;
  std::vector<TrialEvent> events_;
  std::vector<TrialResult> results_;
  std::unique_ptr<Trial> trial_;
  std::optional<TrialGeometry> next_;
  std::size_t item_ = 0;  ///< current plan entry
  int done_in_item_ = 0;  ///< completed (not aborted) trials of the entry
  int level_ = kMinLevel;
  int success_streak_ = 0;
  int failure_streak_ = 0;
  int last_trial_ = 0;  ///< number of the last trial started
  double rest_until_ = 0.0;
  double at_start_since_ = kNaN;  ///< since when the next trial's start condition holds
  double start_s_ = kNaN;
  arm::ArmPose last_pose_{};
  std::optional<arm::ArmPose> last_tracking_;
  std::vector<int> final_levels_;  ///< per plan entry, the level after its last trial
};

}  // namespace armtrack::train
