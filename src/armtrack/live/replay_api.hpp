// The replay API (docs/streaming.md, 'Replay API'): GET /api/replay/ID (what the replay is) and
// GET /api/replay/ID/frames?from=S&to=S (its pose frames in the live stream's JSON, times s of
// replay time). Who computes a replay (offline/session_replay.hpp) is given as a ReplaySource.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/live/frame.hpp"
#include "armtrack/live/server.hpp"

namespace armtrack::live {

/// A session that cannot be replayed, with the HTTP status the replay API answers:
/// 404 no such session, 409 its raw log is missing, 422 the raw log's SHA-256 differs from the
/// stored one, or it is not a replayable log; 503 the store cannot be read. One line.
class ReplayError : public InputError {
 public:
  ReplayError(int status, const std::string& message) : InputError(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

/// One recorded session's frames, as the tracker produced them from its raw log.
struct SessionReplay {
  std::int64_t session = 0;
  std::string patient;     ///< pseudonymous code
  std::string started_at;  ///< UTC ISO 8601
  double rate_hz = 0.0;    ///< arm.json's sample rate, Hz
  int imu_count = 2;       ///< 2 free-space, 1 table-top
  double upper_arm_length_m = 0.0;
  double forearm_length_m = 0.0;
  /// The exercises' workspace the session ran in (train::Workspace::to_json: table height …).
  nlohmann::json workspace;
  /// Oldest first; pose.t is device time, s; seq from 0 within the session; no training state.
  std::vector<LiveFrame> frames;

  /// Device time of the first frame, s (replay time 0); 0 without frames.
  double t0() const { return frames.empty() ? 0.0 : frames.front().pose.t; }
  /// Replay time of the last frame, s.
  double duration_s() const { return frames.empty() ? 0.0 : frames.back().pose.t - t0(); }
  /// Index of the frame shown at replay time `s`: the last one at or before it (clamped).
  std::size_t index_at(double s) const;
  /// Frame `index` as the live stream's pose message (latency 0).
  std::string frame_json(std::size_t index) const;
};

struct ReplaySource {
  /// The patient code of session `id`; nullopt when there is no such session.
  std::function<std::optional<std::string>(std::int64_t id)> patient_of;
  /// The replay of session `id`; nullptr while it is being computed. Throws ReplayError.
  std::function<std::shared_ptr<const SessionReplay>(std::int64_t id)> find;
};

/// Longest window one frames request returns, s of replay time.
inline constexpr double kMaxReplayWindowS = 60.0;

/// The route of /api/replay/: for therapist and admin principals, and for the patient whose
/// session it is (403 otherwise). 200 with the summary or the window, 202 {"status":"preparing"}
/// while the replay is computed, 400 a bad id or window, 404/409/422/503 from ReplayError.
ApiRoute replay_route(ReplaySource source);

}  // namespace armtrack::live
