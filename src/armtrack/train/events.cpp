#include "armtrack/train/events.hpp"

namespace armtrack::train {

std::string_view event_name(EventType type) {
  switch (type) {
    case EventType::kSessionStart:
      return "session_start";
    case EventType::kTrialStart:
      return "trial_start";
    case EventType::kPhase:
      return "phase";
    case EventType::kGrasp:
      return "grasp";
    case EventType::kRelease:
      return "release";
    case EventType::kDrop:
      return "drop";
    case EventType::kObjectAdded:
      return "object_added";
    case EventType::kTrialEnd:
      return "trial_end";
    case EventType::kLevelChange:
      return "level_change";
    case EventType::kSessionEnd:
      return "session_end";
  }
  return "unknown";
}

TrialEvent trial_event(EventType type, double t, int trial, ExerciseKind exercise, int level) {
  TrialEvent e;
  e.type = type;
  e.t = t;
  e.trial = trial;
  e.exercise = exercise;
  e.level = level;
  return e;
}

nlohmann::json TrialEvent::to_json() const {
  nlohmann::json j;
  j["type"] = event_name(type);
  j["t"] = t;
  const bool session_event = type == EventType::kSessionStart || type == EventType::kSessionEnd;
  if (!session_event) {
    j["trial"] = trial;
    j["exercise"] = exercise_name(exercise);
    j["level"] = level;
  }
  switch (type) {
    case EventType::kSessionStart:
      j["session"] = session;
      break;
    case EventType::kTrialStart:
      if (geometry) j["geometry"] = geometry->to_json();
      break;
    case EventType::kPhase:
      j["phase"] = phase_name(phase);
      break;
    case EventType::kGrasp:
    case EventType::kRelease:
    case EventType::kDrop:
    case EventType::kObjectAdded:
      if (object) j["object"] = object->to_json();
      if (!reason.empty()) j["reason"] = reason;
      break;
    case EventType::kTrialEnd:
      if (result) j["result"] = result->to_json();
      break;
    case EventType::kLevelChange:
      j["previous_level"] = previous_level;
      break;
    case EventType::kSessionEnd:
      if (summary) j["summary"] = summary->to_json();
      break;
  }
  return j;
}

}  // namespace armtrack::train
