#include "armtrack/train/trial.hpp"

#include <cmath>

namespace armtrack::train {

Trial::Trial(TrialStart start)
    : objects_(start.geometry.objects),
      geometry_(std::move(start.geometry)),
      workspace_(*start.workspace),
      start_hook_(start.start.hook),
      hook_(start.previous.hook),
      t0_(start.start.t),
      t_(start.previous.t) {}

void Trial::update(const arm::ArmPose& pose, std::vector<TrialEvent>& events) {
  if (finished_) return;
  events_ = &events;
  const double from = std::max(t_, t0_);
  if (pose.t > from) phase_time_[static_cast<std::size_t>(phase_)] += pose.t - from;
  hook_path_.add(pose.t, t_, (pose.hook - hook_).norm());
  hook_ = pose.hook;
  t_ = pose.t;
  step(pose);
  if (!finished_ && elapsed() >= params().time_limit_s) finish(on_time_limit());
  events_ = nullptr;
}

void Trial::abort(double t, Outcome outcome) {
  if (finished_) return;
  if (t > t_) {
    phase_time_[static_cast<std::size_t>(phase_)] += t - std::max(t_, t0_);
    t_ = t;
  }
  finish(outcome);
}

void Trial::set_phase(Phase phase) {
  if (phase == phase_) return;
  phase_ = phase;
  if (!events_) return;
  TrialEvent e =
      trial_event(EventType::kPhase, t_, geometry_.trial, geometry_.exercise, geometry_.level);
  e.phase = phase;
  events_->push_back(std::move(e));
}

void Trial::emit(EventType type, const ObjectState& object, std::string reason) {
  if (!events_) return;
  TrialEvent e = trial_event(type, t_, geometry_.trial, geometry_.exercise, geometry_.level);
  e.object = object;
  e.reason = std::move(reason);
  events_->push_back(std::move(e));
}

void Trial::finish(Outcome outcome) {
  if (finished_) return;
  finished_ = true;
  TrialResult& r = result_;
  r.trial = geometry_.trial;
  r.exercise = geometry_.exercise;
  r.level = geometry_.level;
  r.movement = geometry_.movement;
  r.start_s = t0_;
  r.end_s = t_;
  r.outcome = outcome;
  r.success = outcome == Outcome::kSuccess;
  auto time_in = [&](Phase p) { return phase_time_[static_cast<std::size_t>(p)]; };
  r.movement_time_s = 0.0;
  for (std::size_t p = 0; p < phase_time_.size(); ++p)
    if (static_cast<Phase>(p) != Phase::kHold) r.movement_time_s += phase_time_[p];
  const bool phased = geometry_.exercise == ExerciseKind::kReach ||
                      geometry_.exercise == ExerciseKind::kGraspAndPlace ||
                      geometry_.exercise == ExerciseKind::kBlocks;
  if (phased) {
    r.reach_s = time_in(Phase::kReach);
    const bool handles = geometry_.exercise != ExerciseKind::kReach;
    r.grasp_s = handles ? time_in(Phase::kGrasp) : kNaN;
    r.transport_s = handles ? time_in(Phase::kTransport) : kNaN;
    r.release_s = handles ? time_in(Phase::kRelease) : kNaN;
  }
  fill_metrics(r);
  phase_ = Phase::kNone;
}

void Trial::fill_hook_path(TrialResult& r, double straight) const {
  r.path_length_ratio = straight > 1e-6 ? hook_path_.length() / straight : kNaN;
  r.peak_speed_mps = hook_path_.peak_speed();
  r.sparc = hook_path_.sparc();
}

}  // namespace armtrack::train
