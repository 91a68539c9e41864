// One running trial: the common part of every exercise (phase clock, hook-tip path, time limit,
// events, the result) around an exercise's own rules (exercises.hpp). Times are pose times, s.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/train/events.hpp"
#include "armtrack/train/geometry.hpp"
#include "armtrack/train/movement_record.hpp"
#include "armtrack/train/trial_result.hpp"

namespace armtrack::train {

class Workspace;

/// What a trial starts from.
struct TrialStart {
  TrialGeometry geometry;
  const Workspace* workspace = nullptr;  ///< must outlive the trial
  arm::ArmPose previous;                 ///< the pose before the start (first speed sample)
  arm::ArmPose start;                    ///< the pose the trial starts on
};

class Trial {
 public:
  explicit Trial(TrialStart start);
  virtual ~Trial() = default;
  Trial(const Trial&) = delete;
  Trial& operator=(const Trial&) = delete;

  /// One calibrated pose (the start pose first). Appends the trial's events to `events`.
  void update(const arm::ArmPose& pose, std::vector<TrialEvent>& events);
  /// Ends the trial now as aborted (tracking lost, paused, session stopped) or as skipped.
  void abort(double t, Outcome outcome = Outcome::kAborted);

  bool finished() const { return finished_; }
  /// Valid once finished().
  const TrialResult& result() const { return result_; }
  const TrialGeometry& geometry() const { return geometry_; }
  Phase phase() const { return phase_; }
  /// Objects as they are now (a held one at the hook).
  const std::vector<ObjectState>& objects() const { return objects_; }
  double start_s() const { return t0_; }
  /// Running score shown during the trial: blocks moved so far (blocks), else 0.
  virtual int score() const { return 0; }

 protected:
  /// The exercise's rules for one pose; may call set_phase, emit and finish.
  virtual void step(const arm::ArmPose& pose) = 0;
  /// The exercise's metrics into `r` once the trial ends (base fields and phases are set).
  virtual void fill_metrics(TrialResult& r) const = 0;
  /// Outcome when the time limit passes without finish().
  virtual Outcome on_time_limit() const { return Outcome::kTimeout; }

  void set_phase(Phase phase);
  void emit(EventType type, const ObjectState& object, std::string reason = {});
  void finish(Outcome outcome);

  double now() const { return t_; }
  double elapsed() const { return t_ - t0_; }
  const Workspace& workspace() const { return workspace_; }
  const LevelParams& params() const { return geometry_.params; }
  const MovementRecord& hook_path() const { return hook_path_; }
  const Vec3& start_hook() const { return start_hook_; }
  const Vec3& hook() const { return hook_; }
  /// Path metrics of the hook tip through `straight` (the length of the ideal path), m.
  void fill_hook_path(TrialResult& r, double straight) const;

  std::vector<ObjectState> objects_;

 private:
  TrialGeometry geometry_;
  const Workspace& workspace_;
  std::vector<TrialEvent>* events_ = nullptr;
  Phase phase_ = Phase::kNone;
  std::array<double, 8> phase_time_{};  ///< s, indexed by Phase
  MovementRecord hook_path_;
  Vec3 start_hook_;
  Vec3 hook_;
  double t0_;
  double t_;
  bool finished_ = false;
  TrialResult result_;
};

}  // namespace armtrack::train
