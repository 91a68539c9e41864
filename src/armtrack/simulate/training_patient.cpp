#include "armtrack/simulate/training_patient.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "armtrack/arm/joint_angles.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/offline/rescore.hpp"
#include "armtrack/simulate/arm_ik.hpp"
#include "armtrack/train/training_engine.hpp"

namespace armtrack::simulate {
namespace {

using J = sim::ArmJoints;
using train::EngineStatus;
using train::EventType;
using train::ExerciseKind;
using units::deg_to_rad;

/// Movements are slowed so that no segment turns faster (the sum of the joint rates bounds the
/// forearm's), °/s — below the ADIS16350's 300 °/s range.
constexpr double kMaxRateDps = 250.0;
/// The hook opens and closes at most this fast, mm/s (peak of the minimum-jerk profile).
constexpr double kMaxHookMmPerS = 200.0;
/// The hook opens at most this wide, mm (the simulated hand's range).
constexpr double kWidestMm = 68.0;
/// Margins that keep every decision far from the engine's thresholds, so tracked and true poses
/// agree on it: opening beyond width + tolerance by this much (mm), start positions farther than
/// kSettleFarM or nearer than kSettleNearM to the next start zone, lifts this much above the
/// partition (m).
constexpr double kWideMarginMm = 6.0;
constexpr double kSettleNearM = 0.03;
constexpr double kSettleFarM = 0.10;
constexpr double kLiftMarginM = 0.05;

/// Which trial of each exercise fails on purpose (0-based count of that exercise's trials).
constexpr int kFreezeReach = 3;
constexpr int kNarrowOpening = 1;
constexpr int kDropCup = 1;
/// Table-top range-of-motion sweeps end at this elbow flexion, deg (the hand near the shoulder).
constexpr double kTableTopMaxFlexionDeg = 140.0;

class Patient {
 public:
  Patient(sim::ArmSession& session, const train::Workspace& workspace, std::uint64_t seed,
          bool failures)
      : s_(session),
        ws_(workspace),
        arm_{session.upper_arm_length(), session.forearm_length()},
        rng_(seed * 0xD1B54A32D192ED03ull + 0x5EED),
        failures_(failures),
        table_top_(workspace.mode() == train::WorkspaceMode::kTableTop) {}

  /// The events of the pose at `t`; the engine after that pose.
  void react(double t, const std::vector<train::TrialEvent>& events,
             const train::TrainingEngine& engine) {
    now_ = t;
    for (const train::TrialEvent& e : events) {
      switch (e.type) {
        case EventType::kTrialStart:
          on_trial_start(*e.geometry);
          break;
        case EventType::kGrasp:
          on_grasp();
          break;
        case EventType::kRelease:
        case EventType::kDrop:
          on_let_go();
          break;
        case EventType::kTrialEnd:
          s_.append_block({std::string(train::exercise_name(e.exercise)), e.result->start_s,
                           e.result->end_s, true});
          on_trial_end(engine.geometry());
          break;
        case EventType::kSessionEnd:
          relax();
          break;
        default:
          break;
      }
    }
    // The engine shows "return to start" once the rest is over.
    if (engine.status() == EngineStatus::kWaitingStart && !returning_ && engine.geometry()) {
      returning_ = true;
      go_to_start(*engine.geometry(), reaction());
    }
  }

 private:
  double uni(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double reaction() { return uni(0.25, 0.4); }
  const J& last() const { return s_.last_key(); }
  Vec3 tip() const { return hook_position(last(), arm_); }

  /// Minimum-jerk move to `to`, starting `delay` after now (or when what is queued ends),
  /// taking at least `seconds` (longer if a joint or the hook would be too fast).
  void move(const J& to, double delay, double seconds) {
    const double t0 = std::max(now_ + delay, s_.last_key_time());
    double sum = 0.0;
    for (int i = 0; i < J::kHookMm; ++i) sum += std::abs(to.q[i] - last().q[i]);
    const double hook = std::abs(to.q[J::kHookMm] - last().q[J::kHookMm]);
    seconds = std::max({seconds, 1.875 * sum / deg_to_rad(kMaxRateDps),
                        1.875 * hook / kMaxHookMmPerS});
    if (t0 > s_.last_key_time()) s_.append_key(t0, last());
    s_.append_key(t0 + seconds, to);
  }
  /// The joints with the hook tip at `p` and the hook open `open_mm`.
  J joints_at(const Vec3& p, double open_mm) const {
    std::optional<J> j = table_top_ ? table_top_joints(p, arm_, last())
                                    : reach_joints(p, arm_, last(), ws_.side());
    if (!j) {
      throw std::logic_error("training patient: no arm pose reaches (" + std::to_string(p.x()) +
                             ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + ")");
    }
    j->q[J::kHookMm] = open_mm;
    return *j;
  }
  /// Hook tip to `p` (opening to `open_mm` on the way), a natural duration for the distance.
  void reach(const Vec3& p, double open_mm, double delay) {
    move(joints_at(p, open_mm), delay, 0.6 + 1.2 * (p - tip()).norm());
  }
  void hook_to(double open_mm, double delay, double seconds) {
    J j = last();
    j.q[J::kHookMm] = open_mm;
    move(j, delay, seconds);
  }
  /// Wider than the object's width + tolerance by a clear margin.
  static double wide(const train::TrialGeometry& g) {
    return std::min(kWidestMm, g.params.width_mm + g.params.tolerance_mm + kWideMarginMm);
  }

  /// Where range-of-motion sweeps start: upper arm nearly hanging in the movement's plane, elbow
  /// slightly bent, hook closed.
  J rom_start(train::RomMovement m) const {
    if (table_top_) return sim::table_top_home();  // elbow flexion from the forearm on the table
    J j;
    j.q[J::kElevation] = deg_to_rad(5.0);
    j.q[J::kFlexion] = deg_to_rad(m == train::RomMovement::kElbowFlexion ? 10.0 : 15.0);
    if (m == train::RomMovement::kShoulderAbduction) j.q[J::kPlane] = -ws_.side() * units::kPi / 2.0;
    return j;
  }

  void go_to_start(const train::TrialGeometry& g, double delay) {
    if (g.exercise == ExerciseKind::kRangeOfMotion) {
      move(rom_start(*g.movement), delay, 1.0);
    } else if (g.start) {
      if ((tip() - g.start->position).norm() >= kSettleNearM) reach(g.start->position, 0.0, delay);
    } else {
      // Open-to-width: the hook closed (the start condition), the arm back home to rest.
      if (last().q[J::kHookMm] > 0.0) hook_to(0.0, delay, 0.4);
      if ((tip() - ws_.home()).norm() >= kSettleNearM) reach(ws_.home(), 0.0, 0.0);
    }
  }

  void on_trial_end(const train::TrialGeometry* next) {
    returning_ = false;
    if (!next) return;
    // The start condition must not be borderline during the rest: a start zone the hook tip is
    // near is entered now, one far away waits for the prompt after the rest (then the trial
    // starts once the tip has been inside for the hold, at the same time in tracked and true
    // poses); the hook relaxes (closes) now.
    if (last().q[J::kHookMm] > 0.0) hook_to(0.0, reaction(), 0.4);
    const bool far = next->start && (tip() - next->start->position).norm() >= kSettleFarM;
    if (!far) {
      returning_ = true;
      go_to_start(*next, reaction());
    }
  }

  void on_trial_start(const train::TrialGeometry& g) {
    returning_ = false;
    trial_ = g;
    rep_ = count_[static_cast<int>(g.exercise)]++;
    fail_ = false;
    switch (g.exercise) {
      case ExerciseKind::kReach:
        // The freeze: the patient does not start the movement; the target is >= 10 cm away.
        fail_ = failures_ && rep_ == kFreezeReach;
        if (!fail_) reach(g.targets.front().position, 0.0, reaction());
        break;
      case ExerciseKind::kOpenToWidth: {
        const double tol = g.params.tolerance_mm;
        double open = g.aperture_mm + uni(-0.2, 0.2) * tol;
        fail_ = failures_ && rep_ == kNarrowOpening;
        if (fail_) {
          // Far too narrow (8 mm below the band); a tiny aperture is missed by opening too wide.
          open = g.aperture_mm - tol - 8.0;
          if (open < 6.0) open = std::min(kWidestMm, g.aperture_mm + tol + 8.0);
        }
        const double open_s = uni(0.5, 0.7);  // drawn first: gcc's order as call arguments
        hook_to(open, reaction(), open_s);
        break;
      }
      case ExerciseKind::kGraspAndPlace:
        fail_ = failures_ && rep_ == kDropCup;
        grasp_at(g.objects.front().position, reaction());
        break;
      case ExerciseKind::kBlocks:
        blocks_moved_ = 0;
        grasp_at(g.blocks->supply[1], reaction());
        break;
      case ExerciseKind::kRangeOfMotion:
        sweep(*g.movement, g.target_deg);
        break;
    }
  }

  /// Open wider than the object on the way to it, then close to its width.
  void grasp_at(const Vec3& object, double delay) {
    reach(object, wide(trial_), delay);
    const double delay_s = uni(0.1, 0.2);  // drawn first: gcc's order as call arguments
    hook_to(trial_.params.width_mm + uni(-0.15, 0.15) * trial_.params.tolerance_mm, delay_s, 0.4);
  }

  void sweep(train::RomMovement m, double target_deg) {
    // Well past the target (25°), then back to the start: success on the way back.
    double range = deg_to_rad(target_deg + 25.0);
    const J start = last();
    // Table-top: the hand lifts off the table towards the shoulder, up to a flexion of 140°.
    if (table_top_)
      range = std::min(range, deg_to_rad(kTableTopMaxFlexionDeg) - start.q[J::kFlexion]);
    J top = start;
    top.q[m == train::RomMovement::kElbowFlexion ? J::kFlexion : J::kElevation] += range;
    const double seconds = 1.0 + 0.6 * range;
    move(top, reaction(), seconds);
    move(start, uni(0.2, 0.4), seconds);
  }

  void on_grasp() {
    const double width = last().q[J::kHookMm];
    if (trial_.exercise == ExerciseKind::kGraspAndPlace) {
      const Vec3 up(0, 0, 0.05);
      if (fail_) {
        // The drop: lifts the cup, then opens wide far from the target zone.
        reach(tip() + up, width, uni(0.1, 0.2));
        hook_to(wide(trial_), uni(0.2, 0.4), 0.3);
        return;
      }
      const Vec3 zone = trial_.targets.front().position;
      reach(zone + up, width, uni(0.1, 0.2));
      reach(zone + Vec3(0, 0, 0.005), width, 0.0);
      hook_to(wide(trial_), uni(0.1, 0.2), 0.3);
    } else if (trial_.exercise == ExerciseKind::kBlocks) {
      carry_block_over(width);
    }
  }

  /// Lift the block, carry it over the partition (high enough over its whole thickness, checked
  /// along the planned path), lower it in the other compartment and let go.
  void carry_block_over(double width) {
    const train::BlocksLayout& b = *trial_.blocks;
    const double partition = trial_.params.partition_height_m;
    const Vec3 spot = tip();
    const Vec3 dest = b.destination_centre;
    double lift = partition + kLiftMarginM;
    for (int attempt = 0; attempt < 8; ++attempt, lift += 0.02) {
      const J a = joints_at(spot + Vec3(0, 0, lift), width);
      const J c = joints_at(dest + Vec3(0, 0, lift), width);
      if (lowest_crossing(a, c) >= partition + 0.03) break;
    }
    reach(spot + Vec3(0, 0, lift), width, uni(0.1, 0.2));
    reach(dest + Vec3(0, 0, lift), width, 0.0);
    reach(dest + Vec3(0, 0, 0.01), width, 0.0);
    hook_to(wide(trial_), uni(0.1, 0.2), 0.3);
  }

  /// Lowest height above the table of the tip on the joint-space path a → c while it is within
  /// 2 cm (lateral) of the partition.
  double lowest_crossing(const J& a, const J& c) const {
    double lowest = 1e9;
    for (int i = 0; i <= 200; ++i) {
      const double tau = i / 200.0;
      const double s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
      J j;
      for (int k = 0; k < J::kCount; ++k) j.q[k] = a.q[k] + s * (c.q[k] - a.q[k]);
      const Vec3 p = hook_position(j, arm_);
      if (std::abs(ws_.lateral(p)) <= 0.02) lowest = std::min(lowest, ws_.height(p));
    }
    return lowest;
  }

  void on_let_go() {
    if (trial_.exercise != ExerciseKind::kBlocks) return;
    ++blocks_moved_;
    // A few more than the goal, then back to the start and wait out the time limit.
    if (blocks_moved_ < trial_.params.goal_blocks + 3) {
      grasp_at(trial_.blocks->supply[1], uni(0.1, 0.2));
    } else {
      // Done: close the hook where no block can be taken, lift away and wait.
      hook_to(0.0, reaction(), 0.4);
      reach(tip() + Vec3(0, 0, 0.10), 0.0, 0.0);
    }
  }

  void relax() {
    J rest = sim::table_top_home();
    if (!table_top_) {
      rest = J{};
      rest.q[J::kFlexion] = deg_to_rad(10.0);
    }
    move(rest, reaction(), 1.2);
  }

  sim::ArmSession& s_;
  const train::Workspace& ws_;
  ArmLengths arm_;
  std::mt19937_64 rng_;
  bool failures_;
  bool table_top_;
  double now_ = 0.0;
  bool returning_ = false;
  train::TrialGeometry trial_;
  std::array<int, train::kExerciseKindCount> count_{};
  int rep_ = 0;
  bool fail_ = false;
  int blocks_moved_ = 0;
};

}  // namespace

arm::ArmPose true_pose(const sim::ArmTruth& truth, bool tracking, arm::TrackingMode mode) {
  arm::ArmPose p;
  p.t = truth.t;
  p.mode = mode;
  p.upper_arm = truth.upper_arm;
  p.forearm = truth.forearm;
  p.elbow = truth.elbow;
  p.hook = truth.hook;
  p.hook_open_mm = truth.hook_open_mm;
  p.calibration = tracking ? arm::CalibrationState::kTracking : arm::CalibrationState::kHoldStill;
  p.calibration_progress = tracking ? 1.0 : 0.0;
  p.joints = arm::joint_angles(truth.upper_arm, truth.forearm);
  p.at_rest = !truth.moving;
  return p;
}

TrainingSessionTruth simulate_training_session(sim::ArmSessionParams arm,
                                               const TrainingPatientParams& params) {
  arm.blocks = 0;
  arm.start = params.table_top ? sim::ArmStart::kTableTop : sim::ArmStart::kNposeElbowShoulder;
  auto session = std::make_shared<sim::ArmSession>(arm);
  TrainingSessionTruth out;
  out.workspace =
      params.table_top
          ? train::Workspace::table_top(session->upper_arm_length(), session->forearm_length(),
                                        session->description().elbow_pivot_m)
          : train::Workspace::free_space(session->upper_arm_length(), session->forearm_length());
  const arm::TrackingMode mode =
      params.table_top ? arm::TrackingMode::kTableTop : arm::TrackingMode::kFreeSpace;
  // The protocol's last block is its closing rest; the tracker completes its calibration in it.
  out.tracking_from_s = session->blocks().back().t1;
  train::TrainingEngine engine(params.plan, out.workspace, params.engine_seed);
  Patient patient(*session, out.workspace, arm.seed, params.deliberate_failures);
  const double period = params.sample_period_s > 0 ? params.sample_period_s : 1.0 / arm.rate_hz;
  constexpr double kTail = 2.0;  // s of rest after the plan ends
  double t = 0.0;
  for (std::uint64_t k = 0;; ++k) {
    t = static_cast<double>(k) * period;
    if (engine.done() && t > session->last_key_time() + kTail) break;
    if (t > 3600.0) throw std::logic_error("training patient: the plan did not finish in an hour");
    const arm::ArmPose pose = true_pose(session->truth(t), t >= out.tracking_from_s, mode);
    const std::vector<train::TrialEvent>& events = engine.update(pose);
    patient.react(t, events, engine);
  }
  out.plan_complete = engine.done();
  engine.finish();
  out.trials = engine.results();
  session->append_key(t, session->last_key());
  out.session = std::move(session);
  return out;
}

namespace {

std::unique_ptr<sim::Scenario> make_training_session(const sim::ScenarioOptions& options,
                                                     bool table_top) {
  if (options.seconds > 0)
    throw UsageError(std::string(table_top ? "training-session-table" : "training-session") +
                     " lasts as long as its plan takes; --seconds does not apply");
  sim::ArmSessionParams arm;
  arm.seed = options.seed;
  arm.rate_hz = options.profile.sample_rate_hz;
  TrainingPatientParams p;
  p.table_top = table_top;
  p.engine_seed = options.seed;
  // The board's period, as simulate/run_scenario sets it: the engine sees the poses at the times
  // of the recording's samples.
  p.sample_period_s = static_cast<double>(std::lround(1e6 / arm.rate_hz)) * 1e-6;
  const TrainingSessionTruth truth = simulate_training_session(arm, p);
  sim::MotionScenarioSetup setup = sim::arm_session_setup(truth.session, options);
  // arm.json carries the engine's seed and mode: `armtrack train` re-scores with the same targets.
  setup.arm_json_additions =
      nlohmann::json{
          {"training", offline::training_section_json(p.engine_seed, truth.workspace.mode())}}
          .dump();
  setup.extra_files = {{"plan.json", train::plan_to_json(p.plan).dump(2) + "\n"},
                       {"truth_trials.csv", offline::trials_csv(truth.trials)}};
  return std::make_unique<sim::MotionScenario>(std::move(setup), options);
}

}  // namespace

void register_training_scenarios() {
  static std::once_flag once;
  std::call_once(once, [] {
    sim::register_scenario(
        {"training-session",
         "two-segment arm (upper_arm, forearm IMUs + hook cable): npose-elbow-shoulder start, "
         "then the default training plan performed against the exercise engine (with a "
         "timeout, a too-narrow opening and a drop); plan.json, truth_trials.csv",
         0.0, [](const sim::ScenarioOptions& o) { return make_training_session(o, false); }});
    sim::register_scenario(
        {"training-session-table",
         "one-IMU board (forearm IMU + hook cable), elbow resting on a pivot: table-top start, "
         "then the default plan's table-top exercises (reach on the table, open-to-width, "
         "grasp-and-place, blocks, elbow-flexion range) with the same deliberate failures; "
         "plan.json, truth_trials.csv",
         0.0, [](const sim::ScenarioOptions& o) { return make_training_session(o, true); }});
  });
}

}  // namespace armtrack::simulate
