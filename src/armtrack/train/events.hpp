// What the engine reports as it goes: session and trial starts and ends, phase changes, grasps,
// releases, drops, level changes (docs/training.md, "Events"). Each has a JSON form for the
// WebSocket stream and for recordings.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "armtrack/train/exercise.hpp"
#include "armtrack/train/geometry.hpp"
#include "armtrack/train/trial_result.hpp"

namespace armtrack::train {

enum class EventType : std::uint8_t {
  kSessionStart,  ///< first calibrated pose; `session` holds plan, workspace and seed
  kTrialStart,    ///< `geometry`: what to draw
  kPhase,         ///< `phase`: the phase entered
  kGrasp,         ///< `object` taken by the hook
  kRelease,       ///< `object` let go where it counts (target zone / over the partition)
  kDrop,          ///< `object` lost; `reason`: "opened" (hook opened too wide) or "partition"
  kObjectAdded,   ///< blocks: a new block in the supply (`object`)
  kTrialEnd,      ///< `result`
  kLevelChange,   ///< `level` is the new level, `previous_level` the old one
  kSessionEnd,    ///< `summary`
};

std::string_view event_name(EventType type);

struct TrialEvent {
  EventType type = EventType::kTrialStart;
  double t = 0.0;  ///< pose time, s
  int trial = 0;   ///< trial number (0 for session events)
  ExerciseKind exercise = ExerciseKind::kReach;
  int level = 0;
  Phase phase = Phase::kNone;
  int previous_level = 0;
  std::string reason;
  std::optional<ObjectState> object;
  std::optional<TrialGeometry> geometry;
  std::optional<TrialResult> result;
  std::optional<SessionSummary> summary;
  nlohmann::json session;  ///< session_start only

  /// {"type": "...", "t": s, "trial": n, "exercise": "...", "level": n, ...type's fields}.
  nlohmann::json to_json() const;
};

/// An event of `type` about trial `trial` (its other fields empty).
TrialEvent trial_event(EventType type, double t, int trial, ExerciseKind exercise, int level);

}  // namespace armtrack::train
