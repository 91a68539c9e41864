// The session around the exercises: waiting for calibration, rests and the return to start,
// adaptive levels, lost tracking, stopping, determinism, and the JSON / CSV forms.
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "armtrack/train/training_engine.hpp"
#include "patient.hpp"

namespace armtrack::train {
namespace {

using testing::Patient;
using testing::perform_next;
using testing::single;

const Workspace kFree = Workspace::free_space(0.30, 0.33);

/// Reach trial: succeed (touch the target) or fail (stay home until the time limit).
void reach(TrainingEngine& engine, Patient& patient, bool succeed) {
  while (engine.status() == EngineStatus::kResting) patient.step();
  if (engine.status() == EngineStatus::kWaitingStart) patient.move(kFree.home(), 0.3);
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial, 1.0));
  const int trials = static_cast<int>(engine.results().size());
  if (succeed) {
    patient.move(engine.geometry()->targets[0].position, 0.8);
    patient.hold(0.4);
  } else {
    while (static_cast<int>(engine.results().size()) == trials) patient.hold(0.1);
  }
  ASSERT_EQ(static_cast<int>(engine.results().size()), trials + 1);
}

TEST(TrainingEngine, WaitsForCalibrationThenRests) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1, 2.0), kFree, 1);
  Patient patient(engine, kFree.home());
  patient.set_calibration(arm::CalibrationState::kShoulderCycles);
  patient.hold(5.0);
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingCalibration);
  EXPECT_TRUE(patient.events().empty());
  EXPECT_EQ(engine.geometry(), nullptr);
  patient.set_calibration(arm::CalibrationState::kTracking);
  patient.step();
  ASSERT_EQ(patient.events().size(), 1u);
  EXPECT_EQ(patient.events()[0].type, EventType::kSessionStart);
  EXPECT_EQ(engine.status(), EngineStatus::kResting);
  ASSERT_NE(engine.geometry(), nullptr);  // the next trial is known during the rest
  patient.hold(1.98);
  EXPECT_EQ(engine.status(), EngineStatus::kResting);
  patient.hold(0.03);
  EXPECT_EQ(engine.status(), EngineStatus::kInTrial);  // at home: starts right after the rest
  EXPECT_NEAR(engine.results().empty() ? patient.events_of(EventType::kTrialStart).at(0).t : 0.0,
              7.0, 1e-9);
}

TEST(TrainingEngine, WaitsForTheReturnToStart) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1), kFree, 1);
  Patient patient(engine, kFree.home() + Vec3(0.2, 0.0, 0.0));
  patient.hold(3.0);
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingStart);
  patient.move(kFree.home(), 0.5);
  patient.hold(0.2);  // in the start zone for the last 0.2 s of the move + 0.2 s: < kStartHoldS
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingStart);
  patient.hold(0.2);
  EXPECT_EQ(engine.status(), EngineStatus::kInTrial);
}

TEST(TrainingEngine, AdaptiveLevels) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 7), kFree, 1);
  Patient patient(engine, kFree.home());
  for (bool ok : {true, true, true, false, false, true, true}) reach(engine, patient, ok);
  std::vector<int> levels;
  for (const auto& r : engine.results()) levels.push_back(r.level);
  EXPECT_EQ(levels, (std::vector<int>{1, 1, 1, 2, 2, 1, 1}));
  const auto changes = patient.events_of(EventType::kLevelChange);
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].previous_level, 1);
  EXPECT_EQ(changes[0].level, 2);
  EXPECT_EQ(changes[0].trial, 3);
  EXPECT_EQ(changes[1].level, 1);
  EXPECT_TRUE(engine.done());
  const SessionSummary s = patient.events_of(EventType::kSessionEnd).at(0).summary.value();
  EXPECT_EQ(s.trials, 7);
  EXPECT_EQ(s.successes, 5);
  ASSERT_EQ(s.exercises.size(), 1u);
  EXPECT_EQ(s.exercises[0].final_level, 1);
}

TEST(TrainingEngine, AdaptiveRuleFromThePlanAndClamped) {
  TrainingPlan plan = single(ExerciseKind::kReach, 5, 4);
  plan.adaptive.up_after = 1;
  plan.adaptive.down_after = 1;
  TrainingEngine engine(plan, kFree, 1);
  Patient patient(engine, kFree.home());
  reach(engine, patient, true);  // at the top: stays 5
  reach(engine, patient, false);
  reach(engine, patient, false);
  reach(engine, patient, true);
  std::vector<int> levels;
  for (const auto& r : engine.results()) levels.push_back(r.level);
  EXPECT_EQ(levels, (std::vector<int>{5, 5, 4, 3}));

  plan.adaptive.enabled = false;
  TrainingEngine fixed(plan, kFree, 1);
  Patient p2(fixed, kFree.home());
  for (bool ok : {false, false, false, false}) reach(fixed, p2, ok);
  for (const auto& r : fixed.results()) EXPECT_EQ(r.level, 5);
  EXPECT_TRUE(p2.events_of(EventType::kLevelChange).empty());
}

/// After an aborted first trial of a one-reach plan: the running trial is number 2 with a new
/// target; touching it ends the session with one trial done and one aborted.
void expect_repeated_then_done(TrainingEngine& engine, Patient& patient, const Vec3& first_target) {
  EXPECT_EQ(engine.trial_number(), 2);
  EXPECT_NE(engine.geometry()->targets[0].position, first_target);  // a new trial, new target
  patient.move(engine.geometry()->targets[0].position, 0.8);
  patient.hold(0.4);
  EXPECT_TRUE(engine.done());
  EXPECT_EQ(engine.summary().trials, 1);
  EXPECT_EQ(engine.summary().aborted, 1);
}

TEST(TrainingEngine, LostTrackingAbortsAndRepeatsTheTrial) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1), kFree, 1);
  Patient patient(engine, kFree.home());
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  const Vec3 first_target = engine.geometry()->targets[0].position;
  patient.hold(0.5);
  patient.set_calibration(arm::CalibrationState::kHoldStill);
  patient.step();
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingCalibration);
  ASSERT_EQ(engine.results().size(), 1u);
  EXPECT_EQ(engine.results()[0].outcome, Outcome::kAborted);
  patient.hold(2.0);
  patient.set_calibration(arm::CalibrationState::kTracking);
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  expect_repeated_then_done(engine, patient, first_target);
}

TEST(TrainingEngine, FinishStopsTheSession) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 3), kFree, 1);
  Patient patient(engine, kFree.home());
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  patient.hold(0.5);
  const auto& events = engine.finish();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].type, EventType::kTrialEnd);
  EXPECT_EQ(events[0].result->outcome, Outcome::kAborted);
  EXPECT_EQ(events[1].type, EventType::kSessionEnd);
  EXPECT_TRUE(engine.done());
  patient.hold(1.0);
  EXPECT_TRUE(engine.finish().empty());
}

TEST(TrainingEngine, PauseAbortsTheTrialAndHoldsEverythingUntilResume) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1, 1.0), kFree, 1);
  Patient patient(engine, kFree.home());
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  const Vec3 first_target = engine.geometry()->targets[0].position;
  patient.hold(0.5);
  const auto paused = engine.pause();
  ASSERT_EQ(paused.size(), 1u);
  EXPECT_EQ(paused[0].type, EventType::kTrialEnd);
  EXPECT_EQ(paused[0].result->outcome, Outcome::kAborted);
  EXPECT_EQ(engine.status(), EngineStatus::kPaused);
  EXPECT_EQ(engine.state_json()["status"], "paused");
  EXPECT_TRUE(engine.state_json()["time_left_s"].is_null());
  patient.hold(30.0);  // longer than any time limit or rest: nothing happens
  EXPECT_EQ(engine.status(), EngineStatus::kPaused);
  EXPECT_EQ(engine.results().size(), 1u);
  EXPECT_TRUE(engine.pause().empty());
  EXPECT_TRUE(engine.skip().empty());  // nothing to skip while paused
  EXPECT_TRUE(engine.resume().empty());
  patient.step();
  EXPECT_EQ(engine.status(), EngineStatus::kResting);  // a fresh rest first
  patient.hold(0.9);
  EXPECT_EQ(engine.status(), EngineStatus::kResting);
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial, 0.7));
  expect_repeated_then_done(engine, patient, first_target);  // the aborted trial is repeated
}

TEST(TrainingEngine, PauseBeforeTheSessionWaitsForResume) {
  TrainingEngine engine(single(ExerciseKind::kReach, 1, 1), kFree, 1);
  Patient patient(engine, kFree.home());
  engine.pause();
  patient.hold(1.0);
  EXPECT_TRUE(patient.events().empty());
  engine.resume();
  patient.step();
  ASSERT_EQ(patient.events().size(), 1u);
  EXPECT_EQ(patient.events()[0].type, EventType::kSessionStart);
}

TEST(TrainingEngine, SkipEndsTheRestThenSkipsTheTrialAsARepetition) {
  TrainingPlan plan = single(ExerciseKind::kReach, 1, 2, 5.0);
  plan.adaptive.up_after = 1;
  plan.adaptive.down_after = 1;
  TrainingEngine engine(plan, kFree, 1);
  Patient patient(engine, kFree.home() + Vec3(0.3, 0.0, 0.0));  // away from the start zone
  patient.hold(1.0);
  ASSERT_EQ(engine.status(), EngineStatus::kResting);
  EXPECT_TRUE(engine.skip().empty());
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingStart);  // the rest is over
  patient.hold(2.0);
  EXPECT_EQ(engine.status(), EngineStatus::kWaitingStart);  // still not at the start
  const auto skipped = engine.skip();  // the waiting trial starts and is skipped at once
  ASSERT_GE(skipped.size(), 2u);       // trial_start, its first phase, trial_end
  EXPECT_EQ(skipped.front().type, EventType::kTrialStart);
  EXPECT_EQ(skipped.back().type, EventType::kTrialEnd);
  EXPECT_EQ(skipped.back().result->outcome, Outcome::kSkipped);
  EXPECT_FALSE(skipped.back().result->success);
  EXPECT_EQ(skipped.back().result->to_json()["outcome"], "skipped");
  patient.move(kFree.home(), 0.5);
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  patient.hold(0.5);
  const auto second = engine.skip();  // a running trial: skipped; it was the last repetition
  ASSERT_EQ(second.size(), 2u);
  EXPECT_EQ(second[0].result->outcome, Outcome::kSkipped);
  EXPECT_EQ(second[1].type, EventType::kSessionEnd);
  EXPECT_TRUE(engine.done());
  EXPECT_TRUE(engine.skip().empty());
  // Skipped trials neither change the level (up/down after 1) nor count as trials.
  EXPECT_EQ(engine.results()[1].level, 1);
  EXPECT_TRUE(patient.events_of(EventType::kLevelChange).empty());
  const SessionSummary s = second[1].summary.value();
  EXPECT_EQ(s.trials, 0);
  EXPECT_EQ(s.skipped, 2);
  EXPECT_EQ(s.to_json()["skipped"], 2);
}

/// Plays the default plan with a correct patient; returns every event as JSON text, and the CSV.
std::pair<std::string, std::string> play_default(const Workspace& ws, std::uint64_t seed) {
  TrainingEngine engine(default_plan(), ws, seed);
  Patient patient(engine, ws.home());
  while (!engine.done() && patient.t() < 900.0) perform_next(engine, patient);
  EXPECT_TRUE(engine.done());
  std::string events;
  for (const auto& e : patient.events()) events += e.to_json().dump() + "\n";
  std::string csv = trial_csv_header() + "\n";
  for (const auto& r : engine.results()) csv += r.to_csv_row() + "\n";
  return {events, csv};
}

TEST(TrainingEngine, DefaultPlanPlayedThroughAndDeterministic) {
  for (const Workspace& ws : {kFree, Workspace::table_top(0.30, 0.33)}) {
    const auto a = play_default(ws, 7);
    const auto b = play_default(ws, 7);
    EXPECT_EQ(a.first, b.first);
    EXPECT_EQ(a.second, b.second);
    EXPECT_NE(play_default(ws, 8).first, a.first);  // other targets
    // Every planned trial succeeded.
    std::istringstream csv(a.second);
    std::string line;
    std::getline(csv, line);
    int rows = 0;
    while (std::getline(csv, line)) {
      ++rows;
      EXPECT_NE(line.find(",1,"), std::string::npos) << line;
    }
    int planned = 0;
    for (const auto& item : default_plan().exercises) planned += item.repetitions;
    EXPECT_EQ(rows, planned);
  }
}

TEST(TrainingEngine, JsonAndCsvForms) {
  TrainingEngine engine(default_plan(), kFree, 3);
  Patient patient(engine, kFree.home());
  while (!engine.done() && patient.t() < 900.0) perform_next(engine, patient);
  const auto& columns = trial_csv_columns();
  EXPECT_EQ(columns[0], "exercise");
  EXPECT_EQ(columns[4], "success");
  std::set<std::string> types;
  for (const auto& e : patient.events()) {
    const auto j = e.to_json();
    types.insert(j.at("type").get<std::string>());
    EXPECT_TRUE(j.contains("t"));
    if (e.type == EventType::kTrialStart) {
      const auto& g = j.at("geometry");
      EXPECT_EQ(g.at("exercise"), j.at("exercise"));
      EXPECT_TRUE(g.contains("targets") && g.contains("objects") && g.contains("time_limit_s"));
      if (e.exercise == ExerciseKind::kReach) {
        EXPECT_EQ(g.at("targets").size(), 1u);
        EXPECT_EQ(g.at("targets")[0].at("position").size(), 3u);
        EXPECT_GT(g.at("targets")[0].at("radius_m").get<double>(), 0.0);
      }
      if (e.exercise == ExerciseKind::kBlocks) {
        EXPECT_TRUE(g.contains("partition"));
      }
    }
    if (e.type == EventType::kTrialEnd) {
      const auto& r = j.at("result");
      for (const auto& c : columns) EXPECT_TRUE(r.contains(std::string(c))) << c;
      const std::string row = e.result->to_csv_row();
      EXPECT_EQ(static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')),
                columns.size() - 1);
    }
    if (e.type == EventType::kSessionStart) {
      EXPECT_EQ(parse_plan(j.at("session").at("plan").dump()), default_plan());
      EXPECT_EQ(j.at("session").at("workspace").at("mode"), "free_space");
    }
  }
  for (const char* t : {"session_start", "trial_start", "phase", "grasp", "release", "object_added",
                        "trial_end", "session_end"})
    EXPECT_TRUE(types.count(t)) << t;
  // The viewer's state.
  const auto state = engine.state_json();
  EXPECT_EQ(state.at("status"), "done");
  EXPECT_TRUE(state.at("objects").is_array());
}

TEST(TrainingEngine, ViewerStateDuringATrial) {
  TrainingEngine engine(single(ExerciseKind::kGraspAndPlace, 1, 1), kFree, 3);
  Patient patient(engine, kFree.home());
  ASSERT_TRUE(patient.wait_for(EngineStatus::kInTrial));
  patient.hold(1.0);
  const auto s = engine.state_json();
  EXPECT_EQ(s.at("status"), "trial");
  EXPECT_EQ(s.at("exercise"), "grasp_and_place");
  EXPECT_EQ(s.at("trial"), 1);
  EXPECT_NEAR(s.at("time_left_s").get<double>(), engine.geometry()->params.time_limit_s - 1.0,
              0.011);
  EXPECT_EQ(s.at("objects").size(), 1u);
  EXPECT_EQ(s.at("objects")[0].at("kind"), "cup");
}

}  // namespace
}  // namespace armtrack::train
