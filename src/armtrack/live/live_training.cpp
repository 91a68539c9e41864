#include "armtrack/live/live_training.hpp"

#include <algorithm>
#include <limits>

#include "armtrack/live/frame.hpp"
#include "armtrack/train/training_engine.hpp"
#include "armtrack/train/trial_result.hpp"

namespace armtrack::live {

namespace {

using nlohmann::json;

/// [x, y, z, radius] of a target, m.
json target_json(const train::Target& t) {
  return json::array({t.position.x(), t.position.y(), t.position.z(), t.radius_m});
}

}  // namespace

train::WorkspaceMode workspace_mode_for(const std::vector<std::string>& segments) {
  const bool upper = std::find(segments.begin(), segments.end(), "upper_arm") != segments.end();
  return upper ? train::WorkspaceMode::kFreeSpace : train::WorkspaceMode::kTableTop;
}

LiveTraining::LiveTraining(train::TrainingPlan plan, train::Workspace workspace, std::uint64_t seed,
                           Publish publish, TrainingObserver* observer)
    : next_plan_(std::move(plan)),
      workspace_(std::move(workspace)),
      seed_(seed),
      publish_(std::move(publish)),
      observer_(observer),
      last_pose_s_(std::numeric_limits<double>::quiet_NaN()) {
  std::lock_guard lock(mutex_);
  new_engine();
}

LiveTraining::~LiveTraining() = default;

const std::vector<std::string_view>& LiveTraining::actions() {
  static const std::vector<std::string_view> names{"start", "pause", "resume", "next"};
  return names;
}

void LiveTraining::new_engine() {
  engine_ = std::make_unique<train::TrainingEngine>(next_plan_, workspace_, seed_);
  ++session_;
  if (observer_)
    observer_->session_started(session_, train::plan_to_json(next_plan_), workspace_.mode(), seed_,
                               last_pose_s_);
  publish_geometry_if_changed();
}

nlohmann::json LiveTraining::update(const arm::ArmPose& pose) {
  std::lock_guard lock(mutex_);
  last_pose_s_ = pose.t;
  publish_events(engine_->update(pose));
  publish_geometry_if_changed();
  json state = engine_->state_json();
  state["session"] = session_;
  const train::TrialGeometry* g = engine_->geometry();
  json targets = json::array();
  if (g)
    for (const train::Target& t : g->targets) targets.push_back(target_json(t));
  state["targets"] = std::move(targets);
  state["start"] = g && g->start ? target_json(*g->start) : json(nullptr);
  return state;
}

void LiveTraining::announce() {
  std::lock_guard lock(mutex_);
  published_geometry_ = -1;
  publish_geometry_if_changed();
}

double LiveTraining::last_pose_s() const {
  std::lock_guard lock(mutex_);
  return last_pose_s_;
}

void LiveTraining::publish_events(const std::vector<train::TrialEvent>& events) {
  if (observer_)
    for (const train::TrialEvent& e : events) observer_->event(session_, e);
  if (!publish_) return;
  for (const train::TrialEvent& e : events) {
    const json msg = {
        {"type", "train"}, {"v", kStreamVersion}, {"session", session_}, {"event", e.to_json()}};
    publish_(msg.dump(), {});
  }
}

void LiveTraining::publish_geometry_if_changed() {
  const train::TrialGeometry* g = engine_->geometry();
  const long long key = session_ * 1000000LL + (g ? g->trial : 0);
  if (key == published_geometry_ || !publish_) return;
  published_geometry_ = key;
  const json msg = {{"type", "train_geometry"},
                    {"v", kStreamVersion},
                    {"session", session_},
                    {"trial", g ? g->trial : 0},
                    {"workspace", workspace_.to_json()},
                    {"geometry", g ? g->to_json() : json(nullptr)}};
  publish_(msg.dump(), "train_geometry");
}

LiveTraining::ControlResult LiveTraining::control(std::string_view action) {
  std::lock_guard lock(mutex_);
  using train::EngineStatus;
  const EngineStatus status = engine_->status();
  const std::string now(train::status_name(status));
  if (action == "start") {
    publish_events(engine_->finish());
    new_engine();
    return {};
  }
  if (status == EngineStatus::kDone && action != "start")
    return {false, "the session is over; start begins a new one"};
  if (action == "pause") {
    if (status == EngineStatus::kPaused) return {false, "already paused"};
    publish_events(engine_->pause());
  } else if (action == "resume") {
    if (status != EngineStatus::kPaused) return {false, "not paused (" + now + ")"};
    publish_events(engine_->resume());
  } else if (action == "next") {
    if (status != EngineStatus::kResting && status != EngineStatus::kWaitingStart &&
        status != EngineStatus::kInTrial)
      return {false, "nothing to skip now (" + now + ")"};
    publish_events(engine_->skip());
  } else {
    return {false, "unknown action"};
  }
  if (observer_) observer_->control(session_, action, last_pose_s_);
  publish_geometry_if_changed();
  return {};
}

nlohmann::json LiveTraining::next_plan_json() const {
  std::lock_guard lock(mutex_);
  return train::plan_to_json(next_plan_);
}

void LiveTraining::set_next_plan(const std::string& text) {
  train::TrainingPlan plan = train::parse_plan(text, "plan");
  // The engine refuses what this board's workspace cannot do (InputError, one line).
  const train::TrainingEngine check(plan, workspace_, seed_);
  std::lock_guard lock(mutex_);
  next_plan_ = std::move(plan);
}

nlohmann::json LiveTraining::trials_json() const {
  std::vector<train::TrialResult> results;
  train::SessionSummary summary;
  json head;
  {
    std::lock_guard lock(mutex_);
    results = engine_->results();
    summary = engine_->summary();
    head = {{"session", session_},
            {"status", train::status_name(engine_->status())},
            {"seed", engine_->seed()},
            {"plan", train::plan_to_json(engine_->plan())},
            {"workspace", engine_->workspace().to_json()}};
  }
  json trials = json::array();
  for (const train::TrialResult& r : results) trials.push_back(r.to_json());
  head["trials"] = std::move(trials);
  head["summary"] = summary.to_json();
  return head;
}

nlohmann::json LiveTraining::live_json() const {
  json j = trials_json();
  json now;
  {
    std::lock_guard lock(mutex_);
    now = engine_->state_json();
    now["session"] = session_;
  }
  now.erase("objects");
  j["now"] = std::move(now);
  return j;
}

void LiveTraining::instruct(const std::string& text, const std::string& from) {
  std::lock_guard lock(mutex_);
  if (!publish_) return;
  const json msg = {{"type", "instruction"}, {"v", kStreamVersion},    {"text", text},
                    {"from", from},          {"session", session_}, {"at_s", train::number_or_null(last_pose_s_)}};
  publish_(msg.dump(), "instruction");
}

}  // namespace armtrack::live
