// Each exercise on synthetic pose streams: success, timeout, too-narrow opening, drop, and the
// metrics against analytically known values (straight-line path ratio 1, minimum-jerk peak speed
// 1.875 D/T, SPARC of a minimum-jerk reach, the range of a known sweep).
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/train/sparc.hpp"
#include "armtrack/train/training_engine.hpp"
#include "patient.hpp"

namespace armtrack::train {
namespace {

using testing::move_block;
using testing::Patient;
using testing::single;
using units::deg_to_rad;

const Workspace kFree = Workspace::free_space(0.30, 0.33);

/// Runs until the first trial has started; returns its geometry.
TrialGeometry start_first(TrainingEngine& engine, Patient& patient) {
  EXPECT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  return *engine.geometry();
}

TEST(ReachExercise, MinimumJerkReachSucceedsWithKnownMetrics) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1), kFree, 5);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = start_first(engine, patient);
  const Vec3 target = g.targets.at(0).position;
  const double r = g.targets.at(0).radius_m;
  const double start_s = patient.t() - 0.01;
  patient.hold(0.2);
  const double d = (target - patient.hook()).norm();
  const double duration = 1.2;
  const double move_start = patient.t() - 0.01;  // time of the move's sample 0
  patient.move(target, duration);
  patient.hold(0.5);
  ASSERT_TRUE(engine.done());
  ASSERT_EQ(engine.results().size(), 1u);
  const TrialResult& res = engine.results()[0];
  EXPECT_TRUE(res.success);
  EXPECT_EQ(res.outcome, Outcome::kSuccess);
  EXPECT_NEAR(res.start_s, start_s, 1e-9);
  // The dwell ends just before the movement does: the tip is where the profile puts it then.
  const double tau_end = (res.end_s - move_start) / duration;
  EXPECT_NEAR(res.endpoint_error_m, d * (1.0 - testing::min_jerk(tau_end)), 1e-9);
  EXPECT_LT(res.endpoint_error_m, 0.002);
  EXPECT_NEAR(res.path_length_ratio, 1.0, 1e-9);
  EXPECT_NEAR(res.peak_speed_mps, 1.875 * d / duration, 1e-3 * 1.875 * d / duration);
  // The tip enters the target when the remaining distance is r: solve min_jerk(tau) = 1 − r/d.
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2.0;
    (testing::min_jerk(mid) < 1.0 - r / d ? lo : hi) = mid;
  }
  const double entry = 0.2 + lo * duration;
  EXPECT_NEAR(res.movement_time_s, entry, 0.011);
  EXPECT_NEAR(res.reach_s, res.movement_time_s, 1e-12);
  EXPECT_NEAR(res.end_s - res.start_s, res.movement_time_s + g.params.hold_s, 0.011);
  EXPECT_TRUE(std::isnan(res.grasp_s));
  EXPECT_TRUE(std::isnan(res.rom_deg));
  // SPARC of the trial's speed profile = that of the minimum-jerk profile (rests add little).
  std::vector<double> mj;
  for (int i = 0; i <= 120; ++i) mj.push_back(testing::min_jerk_speed(i / 120.0));
  EXPECT_NEAR(res.sparc, sparc(mj, 100.0), 0.05);
  EXPECT_LT(res.sparc, -1.3);
}

TEST(ReachExercise, JerkyReachIsLessSmoothAndLonger) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1), kFree, 5);
  Patient patient(engine, kFree.home());
  const Vec3 target = start_first(engine, patient).targets.at(0).position;
  const Vec3 home = patient.hook();
  const Vec3 side = (target - home).cross(Vec3::UnitZ()).normalized();
  // Stop half-way, off the line, then correct.
  patient.move(home + 0.5 * (target - home) + 0.05 * side, 0.7);
  patient.hold(0.15);
  patient.move(target, 0.6);
  patient.hold(0.5);
  const TrialResult& res = engine.results().at(0);
  EXPECT_TRUE(res.success);
  EXPECT_GT(res.path_length_ratio, 1.01);
  EXPECT_LT(res.sparc, -1.7);
}

TEST(ReachExercise, TimeoutWhenTheTargetIsNotReached) {
  TrainingEngine engine(single(ExerciseKind::kReach, 2, 1), kFree, 5);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = start_first(engine, patient);
  patient.hold(g.params.time_limit_s + 0.5);
  const TrialResult& res = engine.results().at(0);
  EXPECT_FALSE(res.success);
  EXPECT_EQ(res.outcome, Outcome::kTimeout);
  EXPECT_NEAR(res.end_s - res.start_s, g.params.time_limit_s, 1e-9);
  EXPECT_NEAR(res.endpoint_error_m, (g.targets[0].position - kFree.home()).norm(), 1e-12);
  EXPECT_TRUE(std::isnan(res.path_length_ratio));  // it never moved
}

TEST(ReachExercise, DwellMustBeContinuous) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1), kFree, 5);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = start_first(engine, patient);
  const Vec3 target = g.targets[0].position;
  const Vec3 outside = target + Vec3(0, 0, g.targets[0].radius_m + 0.01);
  patient.move(outside, 1.0);
  patient.hold(0.2);
  patient.move(target, 0.02);
  patient.hold(0.2);  // shorter than the 0.3 s dwell
  patient.move(outside, 0.02);
  patient.hold(0.2);
  EXPECT_EQ(engine.status(), EngineStatus::kInTrial);
  patient.move(target, 0.02);
  patient.hold(0.4);
  ASSERT_EQ(engine.results().size(), 1u);
  EXPECT_TRUE(engine.results()[0].success);
  EXPECT_GE(patient.events_of(EventType::kPhase).size(), 4u);  // reach, hold, reach, hold
}

TEST(ReachExercise, TableTopTargetsOnTheArc) {
  const Workspace table = Workspace::table_top(0.30, 0.33);
  TrainingEngine engine(single(ExerciseKind::kReach, 3, 1), table, 9);
  Patient patient(engine, table.home());
  const TrialGeometry g = start_first(engine, patient);
  const Vec3 target = g.targets[0].position;
  EXPECT_NEAR((target - table.centre()).norm(), table.forearm_m(), 1e-12);
  // Sweep the forearm about the pivot (the tip on the arc), not in a straight line.
  const double s_end = table.lateral(target);
  for (int i = 1; i <= 100; ++i) {
    const double s = s_end * testing::min_jerk(i / 100.0);
    patient.move(table.table_point(s), 0.01);
  }
  patient.hold(0.5);
  const TrialResult& res = engine.results().at(0);
  EXPECT_TRUE(res.success);
  const double chord = (target - table.home()).norm();
  EXPECT_NEAR(res.path_length_ratio, std::abs(s_end) / chord, 1e-3);  // arc / chord
}

TEST(OpenToWidthExercise, HoldWithinToleranceSucceeds) {
  TrainingEngine engine(single(ExerciseKind::kOpenToWidth, 1, 1), kFree, 3);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = start_first(engine, patient);
  ASSERT_GT(g.aperture_mm, 0.0);
  patient.hold(0.3);
  patient.open(g.aperture_mm + 3.0, 0.05);  // overshoots by 3 mm, within the 6 mm tolerance
  patient.open(g.aperture_mm + 1.0, 0.05);
  patient.hold(2.5);
  const TrialResult& res = engine.results().at(0);
  EXPECT_TRUE(res.success);
  EXPECT_NEAR(res.aperture_overshoot_mm, 3.0, 1e-9);
  // The 2 s hold was at +1 mm but for the ten samples of the two quick moves.
  EXPECT_NEAR(res.aperture_error_mm, 1.0, 0.1);
  EXPECT_NEAR(res.end_s - res.start_s, res.movement_time_s + 2.0, 0.011);
  EXPECT_TRUE(std::isnan(res.endpoint_error_m));
  EXPECT_TRUE(std::isnan(res.reach_s));
}

TEST(OpenToWidthExercise, TooNarrowTimesOut) {
  TrainingEngine engine(single(ExerciseKind::kOpenToWidth, 1, 1), kFree, 3);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = start_first(engine, patient);
  const double short_by = 2.0 * g.params.tolerance_mm;
  patient.open(g.aperture_mm - short_by, 0.8);
  patient.hold(g.params.time_limit_s);
  const TrialResult& res = engine.results().at(0);
  EXPECT_FALSE(res.success);
  EXPECT_EQ(res.outcome, Outcome::kTimeout);
  EXPECT_NEAR(res.aperture_error_mm, -short_by, 1e-9);  // mean of the last 2 s
  EXPECT_EQ(res.aperture_overshoot_mm, 0.0);
  EXPECT_NEAR(res.movement_time_s, g.params.time_limit_s, 1e-9);
}

TEST(OpenToWidthExercise, WaitsForTheHookToBeClosed) {
  TrainingEngine engine(single(ExerciseKind::kOpenToWidth, 1, 1), kFree, 3);
  Patient patient(engine, kFree.home());
  patient.open(30.0, 0.3);
  patient.hold(3.0);
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingStart);
  patient.open(0.0, 0.3);
  patient.hold(0.4);
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingStart);  // closed for kStartHoldS first
  patient.hold(0.1);
  EXPECT_EQ(engine.status(), EngineStatus::kInTrial);
}

/// Hook to the cup, open wide, close on it, carry it to `to`; returns the geometry.
TrialGeometry pick_up(TrainingEngine& engine, Patient& patient, double open_extra_mm = 8.0) {
  const TrialGeometry g = start_first(engine, patient);
  const ObjectState& cup = g.objects.at(0);
  const double wide = cup.width_mm + g.params.tolerance_mm + open_extra_mm;
  patient.move(cup.position, 1.0, wide);
  patient.open(cup.width_mm, 0.4);
  patient.hold(0.2);
  return g;
}

TEST(GraspAndPlaceExercise, CupCarriedToTheTarget) {
  TrainingEngine engine(single(ExerciseKind::kGraspAndPlace, 1, 1), kFree, 4);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = pick_up(engine, patient);
  ASSERT_EQ(patient.events_of(EventType::kGrasp).size(), 1u);
  // The grasped cup follows the hook.
  const Vec3 target = g.targets[0].position;
  patient.move(g.objects[0].position + 0.5 * (target - g.objects[0].position), 0.5);
  EXPECT_TRUE(engine.objects().at(0).held);
  EXPECT_NEAR((engine.objects()[0].position - patient.hook()).norm(), 0.0, 1e-12);
  patient.move(target, 0.7);
  patient.hold(0.3);
  patient.open(g.objects[0].width_mm + g.params.tolerance_mm + 10.0, 0.3);
  ASSERT_TRUE(engine.done());
  const TrialResult& res = engine.results().at(0);
  EXPECT_TRUE(res.success);
  EXPECT_EQ(patient.events_of(EventType::kRelease).size(), 1u);
  EXPECT_EQ(res.drops, 0.0);
  EXPECT_NEAR(res.endpoint_error_m, 0.0, 1e-12);
  EXPECT_NEAR(res.path_length_ratio, 1.0, 1e-9);  // straight to the cup, straight to the target
  EXPECT_NEAR(res.aperture_overshoot_mm, 8.0, 1e-9);
  EXPECT_GT(res.reach_s, 0.5);
  EXPECT_GT(res.grasp_s, 0.1);
  EXPECT_GT(res.transport_s, 0.3);
  EXPECT_GT(res.release_s, 0.2);
  EXPECT_NEAR(res.reach_s + res.grasp_s + res.transport_s + res.release_s, res.movement_time_s,
              1e-9);
  EXPECT_NEAR(res.movement_time_s, res.end_s - res.start_s, 1e-9);
  EXPECT_LE(std::abs(res.aperture_error_mm), g.params.tolerance_mm);
  // Phases in order.
  std::vector<Phase> phases;
  for (const auto& e : patient.events_of(EventType::kPhase)) phases.push_back(e.phase);
  EXPECT_EQ(phases,
            (std::vector<Phase>{Phase::kReach, Phase::kGrasp, Phase::kTransport, Phase::kRelease}));
}

TEST(GraspAndPlaceExercise, OpeningTooWideWhileCarryingDrops) {
  TrainingEngine engine(single(ExerciseKind::kGraspAndPlace, 1, 1), kFree, 4);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = pick_up(engine, patient);
  const Vec3 half_way =
      g.objects[0].position + 0.5 * (g.targets[0].position - g.objects[0].position);
  patient.move(half_way + Vec3(0, 0, 0.05), 0.6);
  patient.open(g.objects[0].width_mm + g.params.tolerance_mm + 5.0, 0.3);
  ASSERT_TRUE(engine.done());
  const TrialResult& res = engine.results().at(0);
  EXPECT_FALSE(res.success);
  EXPECT_EQ(res.outcome, Outcome::kDrop);
  EXPECT_EQ(res.drops, 1.0);
  const auto drops = patient.events_of(EventType::kDrop);
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0].reason, "opened");
  EXPECT_NEAR(kFree.height(drops[0].object->position), 0.0, 1e-12);  // fell onto the table
  EXPECT_NEAR(res.endpoint_error_m, (half_way - g.targets[0].position).head<2>().norm(), 0.01);
}

TEST(GraspAndPlaceExercise, TooNarrowOpeningNeverGrasps) {
  TrainingEngine engine(single(ExerciseKind::kGraspAndPlace, 1, 1), kFree, 4);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = start_first(engine, patient);
  const ObjectState& cup = g.objects[0];
  // Opens only to the cup's width: never wider than width + tolerance.
  patient.move(cup.position, 1.0, cup.width_mm + g.params.tolerance_mm - 1.0);
  patient.open(cup.width_mm, 0.4);
  patient.move(g.targets[0].position, 1.0);
  patient.hold(g.params.time_limit_s);
  const TrialResult& res = engine.results().at(0);
  EXPECT_EQ(res.outcome, Outcome::kTimeout);
  EXPECT_TRUE(patient.events_of(EventType::kGrasp).empty());
  EXPECT_EQ(res.aperture_overshoot_mm, 0.0);
  EXPECT_TRUE(std::isnan(res.aperture_error_mm));
  EXPECT_NEAR(res.endpoint_error_m, (cup.position - g.targets[0].position).head<2>().norm(), 1e-12);
}

TEST(GraspAndPlaceExercise, ClosingPastTheCupMissesIt) {
  TrainingEngine engine(single(ExerciseKind::kGraspAndPlace, 1, 1), kFree, 4);
  Patient patient(engine, kFree.home());
  const TrialGeometry g = start_first(engine, patient);
  const ObjectState& cup = g.objects[0];
  patient.move(cup.position, 1.0, cup.width_mm + g.params.tolerance_mm + 8.0);
  // Snap shut within one sample: never inside width ± tolerance.
  patient.open(0.0, 0.01);
  patient.hold(0.3);
  EXPECT_TRUE(patient.events_of(EventType::kGrasp).empty());
  patient.open(cup.width_mm + g.params.tolerance_mm + 8.0, 0.3);  // open again, close properly
  patient.open(cup.width_mm, 0.4);
  EXPECT_EQ(patient.events_of(EventType::kGrasp).size(), 1u);
}

TEST(BlocksExercise, CountsBlocksCarriedOverThePartition) {
  for (const Workspace& ws : {kFree, Workspace::table_top(0.30, 0.33)}) {
    TrainingEngine engine(single(ExerciseKind::kBlocks, 1, 1), ws, 2);
    Patient patient(engine, ws.home());
    ASSERT_TRUE(patient.wait_for(EngineStatus::kWaitingStart));
    patient.move(engine.geometry()->blocks->supply[1], 0.5);
    const TrialGeometry g = start_first(engine, patient);
    const double h = g.params.partition_height_m;
    int expected = 0;
    move_block(patient, g, h + 0.03);
    ++expected;
    move_block(patient, g, h - 0.02);  // too low: hits the partition
    move_block(patient, g, h + 0.03);
    ++expected;
    EXPECT_EQ(engine.geometry()->exercise, ExerciseKind::kBlocks);
    while (engine.status() == EngineStatus::kInTrial && patient.t() < g.params.time_limit_s + 30) {
      move_block(patient, g, h + 0.03);
      if (engine.status() == EngineStatus::kInTrial) ++expected;
    }
    const TrialResult& res = engine.results().at(0);
    // The last block may be released just before the time is up, while the hook goes back.
    EXPECT_GE(res.blocks_moved, expected);
    EXPECT_LE(res.blocks_moved, expected + 1);
    EXPECT_GE(res.blocks_moved, g.params.goal_blocks);
    EXPECT_TRUE(res.success);
    EXPECT_EQ(res.drops, 1.0);
    const auto drops = patient.events_of(EventType::kDrop);
    ASSERT_EQ(drops.size(), 1u);
    EXPECT_EQ(drops[0].reason, "partition");
    EXPECT_EQ(static_cast<double>(patient.events_of(EventType::kRelease).size()), res.blocks_moved);
    EXPECT_EQ(patient.events_of(EventType::kObjectAdded).size(),
              patient.events_of(EventType::kGrasp).size());
    EXPECT_NEAR(res.end_s - res.start_s, 60.0, 1e-9);
    EXPECT_NEAR(res.reach_s + res.grasp_s + res.transport_s + res.release_s, 60.0, 1e-9);
  }
}

arm::JointAngles joints(double plane_deg, double elevation_deg, double elbow_deg) {
  arm::JointAngles j;
  j.shoulder_plane = deg_to_rad(plane_deg);
  j.shoulder_elevation = deg_to_rad(elevation_deg);
  j.elbow_flexion = deg_to_rad(elbow_deg);
  return j;
}

TEST(RangeOfMotionExercise, SweepsGiveTheirRange) {
  // Free-space default: the repetitions cycle flexion, abduction, elbow flexion.
  TrainingEngine engine(single(ExerciseKind::kRangeOfMotion, 1, 3), kFree, 1);
  Patient patient(engine, kFree.home());
  patient.set_joints(joints(0, 5, 10));
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  EXPECT_EQ(engine.geometry()->movement, RomMovement::kShoulderFlexion);
  EXPECT_NEAR(engine.geometry()->target_deg, 72.0, 1e-12);  // 0.4 × 180°
  patient.sweep(joints(0, 85, 10), 1.5);
  patient.sweep(joints(0, 5, 10), 1.5);
  ASSERT_EQ(engine.results().size(), 1u);
  EXPECT_TRUE(engine.results()[0].success);
  EXPECT_NEAR(engine.results()[0].rom_deg, 80.0, 0.5 * 80.0 * 0.02);  // ended half-way back
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  EXPECT_EQ(engine.geometry()->movement, RomMovement::kShoulderAbduction);
  // Raising the arm forward does not count as abduction above 20° of elevation.
  patient.sweep(joints(0, 100, 10), 1.5);
  patient.sweep(joints(0, 5, 10), 1.5);
  patient.hold(9.0);
  EXPECT_EQ(engine.results().at(1).outcome, Outcome::kTimeout);
  EXPECT_NEAR(engine.results()[1].rom_deg, 15.0, 0.5);
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  EXPECT_EQ(engine.geometry()->movement, RomMovement::kElbowFlexion);
  patient.sweep(joints(0, 5, 120), 1.5);
  patient.hold(engine.geometry()->params.time_limit_s);  // reached, never came back
  const TrialResult& elbow = engine.results().at(2);
  EXPECT_TRUE(elbow.success);
  EXPECT_NEAR(elbow.rom_deg, 110.0, 1e-9);
  EXPECT_EQ(elbow.movement, RomMovement::kElbowFlexion);
  EXPECT_LT(elbow.sparc, -1.3);
}

TEST(RangeOfMotionExercise, AbductionInItsPlane) {
  TrainingPlan plan = single(ExerciseKind::kRangeOfMotion, 2, 1);
  plan.exercises[0].movement = RomMovement::kShoulderAbduction;
  TrainingEngine engine(plan, kFree, 1);
  Patient patient(engine, kFree.home());
  patient.set_joints(joints(-90, 0, 10));
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  patient.sweep(joints(-90, 100, 10), 1.5);
  patient.sweep(joints(-90, 0, 10), 1.5);
  const TrialResult& res = engine.results().at(0);
  EXPECT_TRUE(res.success);
  EXPECT_GE(res.rom_deg, 100.0 * 0.5);
  EXPECT_LE(res.rom_deg, 100.0);
}

TEST(RangeOfMotionExercise, TableTopAllowsElbowOnly) {
  const Workspace table = Workspace::table_top(0.30, 0.33);
  TrainingPlan plan = single(ExerciseKind::kRangeOfMotion, 1, 2);
  {
    TrainingEngine engine(plan, table, 1);
    Patient patient(engine, table.home());
    ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
    EXPECT_EQ(engine.geometry()->movement, RomMovement::kElbowFlexion);
  }
  plan.exercises[0].movement = RomMovement::kShoulderFlexion;
  EXPECT_THROW(TrainingEngine engine(plan, table, 1), InputError);
}

}  // namespace
}  // namespace armtrack::train
