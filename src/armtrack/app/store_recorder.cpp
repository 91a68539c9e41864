#include "armtrack/app/store_recorder.hpp"

#include <cstdio>
#include <exception>

#include "armtrack/core/error.hpp"

namespace armtrack::app {

StoreRecorder::StoreRecorder(const std::string& db, std::string patient, std::string source)
    : store_(db), patient_(std::move(patient)), source_(std::move(source)) {
  store::check_patient_code(patient_);
  if (!store_.find_patient(patient_))
    throw InputError("no patient '" + patient_ + "' in " + store_.database().location() +
                     " (add it with `armtrack patient add " + patient_ + "`)");
}

template <typename F>
void StoreRecorder::guarded(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    if (!reported_error_)
      std::fprintf(stderr,
                   "armtrack: session store: %s (the run goes on; `armtrack session rebuild` "
                   "recreates the trials from the recording)\n",
                   e.what());
    reported_error_ = true;
  }
}

void StoreRecorder::run_started(const live::LiveRunInfo& info) {
  std::lock_guard lock(mutex_);
  run_ = info;
  begin_pending();
}

void StoreRecorder::begin_pending() {
  if (!pending_ || !run_) return;
  store::NewSession s = std::move(*pending_);
  pending_.reset();
  s.raw_log = std::filesystem::absolute(run_->raw_log);
  s.arm_config_json = run_->arm_config_json;
  guarded([&] {
    current_ = store_.begin_session(s);
    sessions_.push_back(current_);
    if (plan_to_take_) {
      const std::int64_t plan = *plan_to_take_;
      plan_to_take_.reset();
      store_.take_plan(plan, current_);
    }
  });
}

void StoreRecorder::end_current(const std::string& status, double log_to_s) {
  if (current_ == 0) return;
  const std::int64_t id = current_;
  current_ = 0;
  guarded([&] { store_.end_session(id, status, log_to_s, ""); });
}

void StoreRecorder::session_started(int session, const nlohmann::json& plan,
                                    train::WorkspaceMode mode, std::uint64_t seed, double after_s) {
  std::lock_guard lock(mutex_);
  end_current(plan_done_ ? "complete" : "restarted", after_s);
  store::NewSession s;
  s.patient = patient_;
  s.source = source_;
  s.plan_json = plan.dump();
  s.seed = seed;
  s.workspace_mode = std::string(train::workspace_mode_name(mode));
  s.log_format = store::LogFormat::kAtlog;
  s.live_session = session;
  s.log_from_s = after_s;
  planned_trials_ = 0;
  for (const auto& item : plan.value("exercises", nlohmann::json::array()))
    planned_trials_ += item.value("repetitions", 1);
  plan_done_ = false;
  pending_ = std::move(s);
  begin_pending();
}

void StoreRecorder::event(int /*session*/, const train::TrialEvent& e) {
  std::lock_guard lock(mutex_);
  if (current_ == 0) return;
  using train::EventType;
  if (e.type == EventType::kTrialEnd && e.result) {
    guarded([&] { store_.add_trial(current_, *e.result); });
  } else if (e.type == EventType::kSessionStart) {
    guarded([&] { store_.set_calibrated_at(current_, e.t); });
  } else if (e.type == EventType::kSessionEnd && e.summary) {
    // The plan ran to its end (not a "start" that cut it short).
    plan_done_ = e.summary->trials + e.summary->skipped >= planned_trials_;
  }
}

void StoreRecorder::control(int /*session*/, std::string_view action, double after_s) {
  std::lock_guard lock(mutex_);
  if (current_ == 0) return;
  guarded([&] { store_.add_control(current_, {after_s, std::string(action)}); });
}

void StoreRecorder::run_stopped(double last_s) {
  std::lock_guard lock(mutex_);
  const std::int64_t last = current_;
  end_current(plan_done_ ? "complete" : "stopped", last_s);
  if (!run_ || sessions_.empty()) return;
  // The recording is closed now: its SHA-256 for every session it holds.
  guarded([&] {
    const std::string sha = store::file_sha256(run_->raw_log);
    for (const std::int64_t id : sessions_) store_.set_raw_log_sha256(id, sha);
  });
  if (last != 0)
    std::fprintf(stderr, "armtrack: patient %s: session %lld stored\n", patient_.c_str(),
                 static_cast<long long>(last));
}

void StoreRecorder::take_plan_with_first_session(std::int64_t plan) {
  std::lock_guard lock(mutex_);
  plan_to_take_ = plan;
}

std::vector<std::int64_t> StoreRecorder::sessions() const {
  std::lock_guard lock(mutex_);
  return sessions_;
}

}  // namespace armtrack::app
