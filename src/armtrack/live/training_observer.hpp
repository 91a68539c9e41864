// What a live session reports to whoever keeps its record (the session store, in app/) — the
// run's raw log and arm, each engine session's start and plan, its events (trial ends) and the
// patient's controls — so live/ needs no database. Calls come with LiveTraining's lock held, on
// the processing thread (events) or the server's (controls), in order; `after_s` is the pose
// time of the last pose the engine saw (NaN before the first).
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "armtrack/train/events.hpp"
#include "armtrack/train/workspace.hpp"

namespace armtrack::live {

struct LiveRunInfo {
  std::filesystem::path raw_log;  ///< the run's recording (.atlog)
  std::string arm_config_json;    ///< arm.json the tracker runs with (rate as configured)
  std::string board;              ///< the board's name
};

class TrainingObserver {
 public:
  virtual ~TrainingObserver() = default;
  /// The run starts: server listening, board open, the pipeline about to start. The first engine
  /// session_started() came before (when the training was set up); a run that fails to start
  /// gets no run_started() and no run_stopped().
  virtual void run_started(const LiveRunInfo& info) = 0;
  /// An engine session begins: the first when the training is set up, another at each "start".
  virtual void session_started(int session, const nlohmann::json& plan,
                               train::WorkspaceMode mode, std::uint64_t seed, double after_s) = 0;
  /// Every event of the engine (trial_end carries the TrialResult).
  virtual void event(int session, const train::TrialEvent& event) = 0;
  /// A control the engine applied: "pause", "resume", "next" (a "start" is session_started).
  virtual void control(int session, std::string_view action, double after_s) = 0;
  /// The run stops; `last_s` is the pose time of the last pose the engine saw.
  virtual void run_stopped(double last_s) = 0;
};

}  // namespace armtrack::live
