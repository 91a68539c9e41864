// The simulated patient of scenario `training-session` (docs/simulation.md, docs/training.md):
// after the `npose-elbow-shoulder` start protocol, the two-segment arm of sim::ArmSession performs
// a training plan against the exercise engine — minimum-jerk reaches to the engine's targets, hook
// opening profiles (open wider than the object, close on it, carry, open to release), range-of-
// motion sweeps, Box and Blocks — with a few deliberate failures (a freeze that times out, a
// too-narrow opening, a drop). Closed loop on the TRUE poses at generation time: the session is
// stepped at the board's sample times, each true pose goes to a train::TrainingEngine, and the
// patient appends future keyframes when the engine reports something (a reaction time, then the
// movement), so earlier truth never changes. The engine's results on the true poses are the
// session's truth trials. Body frame and units as in sim/arm_session.hpp.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/sim/arm_session.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/trial_result.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::simulate {

struct TrainingPatientParams {
  train::TrainingPlan plan = train::default_plan();
  std::uint64_t engine_seed = 1;  ///< the engine's seed (target placement)
  /// The engine sees a pose every this many seconds (the board's period: 1e6/rate rounded to µs).
  double sample_period_s = 0.0;
  /// Fail on purpose: the 4th reach (no movement: timeout), the 2nd open-to-width (opened far
  /// too narrow: timeout), the 2nd grasp-and-place (opens wide while carrying: drop).
  bool deliberate_failures = true;
  /// One-IMU board: the `table-top` start protocol and the table-top workspace, the elbow on the
  /// pivot of sim's table-top posture (scenario `training-session-table`).
  bool table_top = false;
};

struct TrainingSessionTruth {
  std::shared_ptr<const sim::ArmSession> session;  ///< start protocol + the training, complete
  train::Workspace workspace;  ///< free-space or table-top, from the session's lengths (and pivot)
  double tracking_from_s = 0.0;  ///< true poses count as calibrated from here (protocol end)
  std::vector<train::TrialResult> trials;  ///< the engine on the true poses
  bool plan_complete = false;              ///< the engine reported session_end
};

/// Generates a session: ArmSession(arm) with its start protocol (arm.blocks is ignored: no
/// scripted exercise blocks), then the plan performed closed loop. Throws std::logic_error if the
/// patient cannot reach a target or the plan does not finish within an hour (a patient bug).
TrainingSessionTruth simulate_training_session(sim::ArmSessionParams arm,
                                               const TrainingPatientParams& params);

/// The true state as an ArmPose: segment orientations, elbow, hook tip and opening, ISB joint
/// angles (arm::joint_angles of the true segments), at_rest = no joint moving; calibration
/// kTracking when `tracking`, else kHoldStill.
arm::ArmPose true_pose(const sim::ArmTruth& truth, bool tracking,
                       arm::TrackingMode mode = arm::TrackingMode::kFreeSpace);

/// Adds `training-session` and `training-session-table` to sim's scenario registry (idempotent). run_scenario calls it; call
/// it before sim::list_scenarios() / make_scenario() elsewhere.
void register_training_scenarios();

}  // namespace armtrack::simulate
