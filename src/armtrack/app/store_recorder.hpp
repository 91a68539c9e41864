// A live run's record in the session store (`serve`/`demo --patient`): live::TrainingObserver
// writing each engine session as a store session of the patient, each trial committed as it ends,
// the patient's controls, and at the end the status and the raw log's SHA-256. A database error
// during the run is reported once on stderr and does not stop the run (the raw log stays the
// source of truth; `armtrack session rebuild` recreates the trials from it).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "armtrack/live/training_observer.hpp"
#include "armtrack/store/session_store.hpp"

namespace armtrack::app {

class StoreRecorder final : public live::TrainingObserver {
 public:
  /// Opens the store; throws InputError for an unknown patient or a bad database.
  StoreRecorder(const std::string& db, std::string patient, std::string source);

  void run_started(const live::LiveRunInfo& info) override;
  void session_started(int session, const nlohmann::json& plan, train::WorkspaceMode mode,
                       std::uint64_t seed, double after_s) override;
  void event(int session, const train::TrialEvent& event) override;
  void control(int session, std::string_view action, double after_s) override;
  void run_stopped(double last_s) override;

  /// Marks the prescribed plan `plan` taken by the run's first session (when it is stored).
  void take_plan_with_first_session(std::int64_t plan);

  /// Store ids of the run's sessions, in order.
  std::vector<std::int64_t> sessions() const;

 private:
  void begin_pending();
  void end_current(const std::string& status, double log_to_s);
  template <typename F>
  void guarded(F&& f);

  mutable std::mutex mutex_;
  store::SessionStore store_;
  std::string patient_;
  std::string source_;
  std::optional<live::LiveRunInfo> run_;
  std::optional<store::NewSession> pending_;  ///< an engine session before run_started()
  int planned_trials_ = 0;                    ///< repetitions of the current session's plan
  std::int64_t current_ = 0;                  ///< store id of the current session (0: none)
  bool plan_done_ = false;                    ///< the current session's plan completed
  std::vector<std::int64_t> sessions_;
  bool reported_error_ = false;
  std::optional<std::int64_t> plan_to_take_;  ///< a prescribed plan the first session plays
};

}  // namespace armtrack::app
