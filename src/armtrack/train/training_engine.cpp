#include "armtrack/train/training_engine.hpp"

#include <algorithm>
#include <cmath>

#include "armtrack/core/error.hpp"
#include "armtrack/train/exercises.hpp"

namespace armtrack::train {
namespace {

const std::vector<ObjectState> kNoObjects;

/// The movement of repetition `repetition` of a range-of-motion entry.
RomMovement rom_movement(const PlanItem& item, const Workspace& ws, int repetition) {
  if (item.movement) return *item.movement;
  if (ws.mode() == WorkspaceMode::kTableTop) return RomMovement::kElbowFlexion;
  return static_cast<RomMovement>(repetition % kRomMovementCount);
}

}  // namespace

std::string_view status_name(EngineStatus status) {
  switch (status) {
    case EngineStatus::kWaitingCalibration:
      return "waiting_calibration";
    case EngineStatus::kResting:
      return "rest";
    case EngineStatus::kWaitingStart:
      return "return_to_start";
    case EngineStatus::kInTrial:
      return "trial";
    case EngineStatus::kDone:
      return "done";
    case EngineStatus::kPaused:
      return "paused";
  }
  return "done";
}

TrainingEngine::TrainingEngine(TrainingPlan plan, Workspace workspace, std::uint64_t seed)
    : plan_(std::move(plan)), workspace_(std::move(workspace)), seed_(seed) {
  if (plan_.exercises.empty()) throw InputError("plan: exercises: must not be empty");
  for (std::size_t i = 0; i < plan_.exercises.size(); ++i) {
    const PlanItem& item = plan_.exercises[i];
    if (workspace_.mode() == WorkspaceMode::kTableTop && item.movement &&
        *item.movement != RomMovement::kElbowFlexion)
      throw InputError("plan: exercises[" + std::to_string(i) +
                       "].movement: " + std::string(movement_name(*item.movement)) +
                       " needs the free-space mode (two IMUs); table-top has elbow_flexion only");
  }
  level_ = plan_.exercises.front().level;
  for (const PlanItem& item : plan_.exercises) final_levels_.push_back(item.level);
  events_.reserve(16);
}

TrainingEngine::~TrainingEngine() = default;

const std::vector<TrialEvent>& TrainingEngine::update(const arm::ArmPose& pose) {
  events_.clear();
  if (status_ == EngineStatus::kDone || status_ == EngineStatus::kPaused) {
    last_pose_ = pose;
    if (pose.calibration == arm::CalibrationState::kTracking) last_tracking_ = pose;
    return events_;
  }
  if (pose.calibration != arm::CalibrationState::kTracking) {
    if (trial_) {
      trial_->abort(last_pose_.t);
      end_trial(true);
    }
    if (started_) status_ = EngineStatus::kWaitingCalibration;
    last_pose_ = pose;
    return events_;
  }
  if (!started_) {
    begin_session(pose);
  } else if (status_ == EngineStatus::kWaitingCalibration) {
    rest_until_ = pose.t + plan_.rest_s;
    at_start_since_ = kNaN;
    status_ = EngineStatus::kResting;
  }
  if (status_ == EngineStatus::kResting || status_ == EngineStatus::kWaitingStart) {
    if (!at_start(pose))
      at_start_since_ = kNaN;
    else if (std::isnan(at_start_since_))
      at_start_since_ = pose.t;
  }
  if (status_ == EngineStatus::kResting && pose.t >= rest_until_)
    status_ = EngineStatus::kWaitingStart;
  if (status_ == EngineStatus::kWaitingStart && pose.t - at_start_since_ >= kStartHoldS) {
    start_trial(pose);
  } else if (status_ == EngineStatus::kInTrial) {
    trial_->update(pose, events_);
  }
  last_pose_ = pose;
  last_tracking_ = pose;
  if (trial_ && trial_->finished()) end_trial(true);
  return events_;
}

const std::vector<TrialEvent>& TrainingEngine::finish() {
  events_.clear();
  if (status_ == EngineStatus::kDone) return events_;
  if (trial_) {
    trial_->abort(last_pose_.t);
    end_trial(false);
  }
  end_session(last_pose_.t);
  return events_;
}

const std::vector<TrialEvent>& TrainingEngine::pause() {
  events_.clear();
  if (status_ == EngineStatus::kDone || status_ == EngineStatus::kPaused) return events_;
  if (trial_) {
    trial_->abort(last_pose_.t);
    end_trial(true);
  }
  status_ = EngineStatus::kPaused;
  return events_;
}

const std::vector<TrialEvent>& TrainingEngine::resume() {
  events_.clear();
  // The next tracking pose begins the session, or a fresh rest (update()'s return from
  // waiting for calibration).
  if (status_ == EngineStatus::kPaused) status_ = EngineStatus::kWaitingCalibration;
  return events_;
}

const std::vector<TrialEvent>& TrainingEngine::skip() {
  events_.clear();
  if (status_ == EngineStatus::kResting) {
    rest_until_ = last_pose_.t;
    status_ = EngineStatus::kWaitingStart;
    return events_;
  }
  if (status_ == EngineStatus::kWaitingStart) start_trial(last_pose_);
  if (trial_) {
    trial_->abort(last_pose_.t, Outcome::kSkipped);
    end_trial(true);
  }
  return events_;
}

void TrainingEngine::begin_session(const arm::ArmPose& pose) {
  started_ = true;
  start_s_ = pose.t;
  TrialEvent e = trial_event(EventType::kSessionStart, pose.t, 0, ExerciseKind::kReach, 0);
  e.session = {{"plan", plan_to_json(plan_)}, {"workspace", workspace_.to_json()}, {"seed", seed_}};
  events_.push_back(std::move(e));
  prepare_next(pose.t);
}

void TrainingEngine::prepare_next(double t) {
  const PlanItem& item = plan_.exercises[item_];
  std::optional<RomMovement> movement;
  if (item.exercise == ExerciseKind::kRangeOfMotion)
    movement = rom_movement(item, workspace_, done_in_item_);
  next_ = make_geometry(workspace_, item.exercise, level_, item.params(level_), movement, seed_,
                        last_trial_ + 1);
  rest_until_ = t + plan_.rest_s;
  at_start_since_ = kNaN;
  status_ = EngineStatus::kResting;
}

bool TrainingEngine::at_start(const arm::ArmPose& pose) const {
  if (!next_) return false;
  if (next_->start) return (pose.hook - next_->start->position).norm() <= next_->start->radius_m;
  if (next_->exercise == ExerciseKind::kOpenToWidth) return pose.hook_open_mm <= kClosedHookMm;
  return true;
}

void TrainingEngine::start_trial(const arm::ArmPose& pose) {
  TrialGeometry g = std::move(*next_);
  next_.reset();
  last_trial_ = g.trial;
  TrialEvent e = trial_event(EventType::kTrialStart, pose.t, g.trial, g.exercise, g.level);
  e.geometry = g;
  events_.push_back(std::move(e));
  trial_ = make_trial({std::move(g), &workspace_, last_tracking_.value_or(pose), pose});
  status_ = EngineStatus::kInTrial;
  trial_->update(pose, events_);
}

void TrainingEngine::end_trial(bool prepare) {
  const TrialResult r = trial_->result();
  trial_.reset();
  results_.push_back(r);
  TrialEvent e = trial_event(EventType::kTrialEnd, r.end_s, r.trial, r.exercise, r.level);
  e.result = r;
  events_.push_back(std::move(e));
  if (r.outcome != Outcome::kAborted) {
    ++done_in_item_;
    if (r.outcome != Outcome::kSkipped) adapt(r.success, r.end_s);
    final_levels_[item_] = level_;
    if (done_in_item_ >= plan_.exercises[item_].repetitions) {
      ++item_;
      done_in_item_ = 0;
      success_streak_ = failure_streak_ = 0;
      if (item_ == plan_.exercises.size()) {
        end_session(r.end_s);
        return;
      }
      level_ = plan_.exercises[item_].level;
    }
  }
  if (prepare) prepare_next(r.end_s);
}

void TrainingEngine::adapt(bool success, double t) {
  const AdaptiveRule& rule = plan_.adaptive;
  if (!rule.enabled) return;
  int next = level_;
  if (success) {
    failure_streak_ = 0;
    if (++success_streak_ >= rule.up_after) {
      success_streak_ = 0;
      next = std::min(level_ + 1, kMaxLevel);
    }
  } else {
    success_streak_ = 0;
    if (++failure_streak_ >= rule.down_after) {
      failure_streak_ = 0;
      next = std::max(level_ - 1, kMinLevel);
    }
  }
  if (next == level_) return;
  TrialEvent e =
      trial_event(EventType::kLevelChange, t, last_trial_, plan_.exercises[item_].exercise, next);
  e.previous_level = level_;
  events_.push_back(std::move(e));
  level_ = next;
}

void TrainingEngine::end_session(double t) {
  next_.reset();
  status_ = EngineStatus::kDone;
  TrialEvent e = trial_event(EventType::kSessionEnd, t, 0, ExerciseKind::kReach, 0);
  e.summary = summary();
  e.summary->end_s = t;
  events_.push_back(std::move(e));
}

SessionSummary TrainingEngine::summary() const {
  SessionSummary s;
  s.start_s = start_s_;
  s.end_s = last_pose_.t;
  for (std::size_t i = 0; i < plan_.exercises.size(); ++i) {
    const ExerciseKind kind = plan_.exercises[i].exercise;
    auto it = std::find_if(s.exercises.begin(), s.exercises.end(),
                           [&](const ExerciseSummary& e) { return e.exercise == kind; });
    if (it == s.exercises.end()) {
      s.exercises.push_back({kind, 0, 0, plan_.exercises[i].level, plan_.exercises[i].level});
      it = s.exercises.end() - 1;
    }
    it->final_level = final_levels_[i];  // the last entry of the kind decides
  }
  for (const TrialResult& r : results_) {
    if (r.outcome == Outcome::kAborted || r.outcome == Outcome::kSkipped) {
      ++(r.outcome == Outcome::kAborted ? s.aborted : s.skipped);
      continue;
    }
    ++s.trials;
    s.successes += r.success ? 1 : 0;
    if (r.exercise == ExerciseKind::kBlocks) s.blocks_moved += r.blocks_moved;
    for (ExerciseSummary& e : s.exercises)
      if (e.exercise == r.exercise) {
        ++e.trials;
        e.successes += r.success ? 1 : 0;
      }
  }
  return s;
}

const TrialGeometry* TrainingEngine::geometry() const {
  if (trial_) return &trial_->geometry();
  return next_ ? &*next_ : nullptr;
}

const std::vector<ObjectState>& TrainingEngine::objects() const {
  if (trial_) return trial_->objects();
  return next_ ? next_->objects : kNoObjects;
}

Phase TrainingEngine::phase() const {
  return trial_ ? trial_->phase() : Phase::kNone;
}

int TrainingEngine::trial_number() const {
  if (const TrialGeometry* g = geometry()) return g->trial;
  return last_trial_;
}

nlohmann::json TrainingEngine::state_json() const {
  nlohmann::json j;
  j["t"] = last_pose_.t;
  j["status"] = status_name(status_);
  j["trial"] = trial_number();
  const TrialGeometry* g = geometry();
  j["exercise"] = g ? nlohmann::json(exercise_name(g->exercise)) : nlohmann::json(nullptr);
  j["level"] = g ? g->level : level_;
  j["phase"] = phase_name(phase());
  j["time_left_s"] =
      trial_
          ? nlohmann::json(std::max(0.0, trial_->start_s() + g->params.time_limit_s - last_pose_.t))
          : nlohmann::json(nullptr);
  j["rest_left_s"] = status_ == EngineStatus::kResting
                         ? nlohmann::json(std::max(0.0, rest_until_ - last_pose_.t))
                         : nlohmann::json(nullptr);
  j["score"] = trial_ ? trial_->score() : 0;
  nlohmann::json objects = nlohmann::json::array();
  for (const ObjectState& o : this->objects()) objects.push_back(o.to_json());
  j["objects"] = std::move(objects);
  return j;
}

}  // namespace armtrack::train
