// The HTTP API of a live session's training (docs/streaming.md, "HTTP endpoints"):
// GET /api/trials, GET/PUT/POST /api/plan, POST /api/control. Plain functions of a request (no
// Beast), so tests call them directly; the server has checked token, Origin and Content-Type.
#pragma once

#include <functional>

#include "armtrack/live/server.hpp"

namespace armtrack::live {

class LiveTraining;

struct TrainingApi {
  /// The session's training; nullptr when it runs without (`--no-training`).
  LiveTraining* training = nullptr;
  /// Asks the tracker to redo the start protocol; false when there is no tracker to ask yet.
  std::function<bool()> recalibrate;
};

/// Answers one /api/ request: 200 with JSON, or 4xx with {"error": "<one line>"}.
ApiResponse handle_training_api(const TrainingApi& api, const ApiRequest& request);

}  // namespace armtrack::live
