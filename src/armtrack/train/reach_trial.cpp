// Reach: the hook tip inside the target sphere continuously for the dwell time.
#include "armtrack/train/exercises.hpp"

namespace armtrack::train {
namespace {

class ReachTrial final : public Trial {
 public:
  using Trial::Trial;

 private:
  void step(const arm::ArmPose& pose) override {
    const Target& target = geometry().targets.front();
    distance_ = (pose.hook - target.position).norm();
    if (distance_ <= target.radius_m) {
      if (phase() != Phase::kHold) dwell_start_ = now();
      set_phase(Phase::kHold);
      if (now() - dwell_start_ >= params().hold_s) finish(Outcome::kSuccess);
    } else {
      set_phase(Phase::kReach);
    }
  }

  void fill_metrics(TrialResult& r) const override {
    r.endpoint_error_m = distance_;
    fill_hook_path(r, (hook() - start_hook()).norm());
  }

  double distance_ = kNaN;
  double dwell_start_ = 0.0;
};

}  // namespace

std::unique_ptr<Trial> make_reach_trial(TrialStart start) {
  return std::make_unique<ReachTrial>(std::move(start));
}

}  // namespace armtrack::train
