// The exercise engine of a live session: train::TrainingEngine (the code that scores recordings
// offline) run on every tracked pose on the processing thread, plus what the viewer's controls
// and the HTTP API reach from the server's thread — the patient's buttons (start, pause, resume,
// next), the plan for the next start, the trials of the current session. One mutex guards the
// engine; stream messages go out through `publish` (docs/streaming.md, "Training").
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "armtrack/arm/arm_pose.hpp"
#include "armtrack/live/training_observer.hpp"
#include "armtrack/train/plan.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::train {
class TrainingEngine;
struct TrialEvent;
}  // namespace armtrack::train

namespace armtrack::live {

/// The workspace mode a board's segments allow: both segments → free-space, the forearm alone →
/// table-top (docs/training.md, "Workspace").
train::WorkspaceMode workspace_mode_for(const std::vector<std::string>& segments);

class LiveTraining {
 public:
  /// Sends a stream message to every viewer; `retain_key` non-empty: also to each new viewer
  /// (Server::publish_event). Called with the engine's lock held, so messages keep their order.
  using Publish = std::function<void(std::string message, std::string retain_key)>;

  /// Throws InputError when the plan does not fit the workspace (a shoulder movement on a
  /// table-top board). `observer` (may be null; must outlive this) is told every session
  /// start, event and control.
  LiveTraining(train::TrainingPlan plan, train::Workspace workspace, std::uint64_t seed,
               Publish publish, TrainingObserver* observer = nullptr);
  ~LiveTraining();
  LiveTraining(const LiveTraining&) = delete;
  LiveTraining& operator=(const LiveTraining&) = delete;

  /// Processing thread: one tracked pose. Publishes its events (and a new geometry) and returns
  /// the compact per-frame state for the pose message's `train` field.
  nlohmann::json update(const arm::ArmPose& pose);

  /// Outcome of a control: applied, or refused with a one-line reason (HTTP 409).
  struct ControlResult {
    bool ok = true;
    std::string error;
  };
  /// "start" (a new session with the plan for the next start), "pause", "resume", "next".
  /// Unknown actions are the caller's to refuse.
  ControlResult control(std::string_view action);

  /// The plan the next start() uses, as JSON (train::plan_to_json).
  nlohmann::json next_plan_json() const;
  /// Parses and checks `text` (train::parse_plan, and that it fits the workspace) and makes it
  /// the plan of the next start. Throws InputError (one line) and changes nothing on a bad plan.
  void set_next_plan(const std::string& text);

  /// The current session: number, status, plan, workspace, seed, every finished trial (every
  /// TrialResult field) and the summary (GET /api/trials).
  nlohmann::json trials_json() const;

  /// What a therapist follows live: trials_json() plus `now` — status, trial, exercise, level,
  /// phase, time left and score of the trial under way (the pose message's `train` fields
  /// without the objects).
  nlohmann::json live_json() const;

  /// Publishes a therapist's instruction to every viewer (and retains it for a viewer that
  /// connects later): {"type":"instruction","v":…,"text":…,"from":…,"at_s":…}.
  void instruct(const std::string& text, const std::string& from);

  /// Publishes the current geometry message again (for a server that was not listening yet).
  void announce();

  /// Pose time of the last pose update() had, s (NaN before the first).
  double last_pose_s() const;

  /// Names of the controls control() accepts.
  static const std::vector<std::string_view>& actions();

 private:
  void publish_events(const std::vector<train::TrialEvent>& events);
  void publish_geometry_if_changed();
  void new_engine();

  mutable std::mutex mutex_;
  train::TrainingPlan next_plan_;
  train::Workspace workspace_;
  std::uint64_t seed_;
  Publish publish_;
  TrainingObserver* observer_;
  double last_pose_s_;
  std::unique_ptr<train::TrainingEngine> engine_;
  int session_ = 0;                    ///< 1 for the first session, +1 per start
  long long published_geometry_ = -1;  ///< session·10⁶ + trial of the last geometry message
};

}  // namespace armtrack::live
