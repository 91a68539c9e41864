// Open-to-width: the hook opening within aperture ± tolerance continuously for the hold time.
#include <algorithm>
#include <cmath>

#include "armtrack/train/exercises.hpp"

namespace armtrack::train {
namespace {

class OpenToWidthTrial final : public Trial {
 public:
  explicit OpenToWidthTrial(TrialStart start) : Trial(std::move(start)) { samples_.reserve(2048); }

 private:
  void step(const arm::ArmPose& pose) override {
    const double target = geometry().aperture_mm;
    samples_.push_back({pose.t, pose.hook_open_mm});
    peak_ = std::max(peak_, pose.hook_open_mm);
    if (std::abs(pose.hook_open_mm - target) <= params().tolerance_mm) {
      if (phase() != Phase::kHold) hold_start_ = now();
      set_phase(Phase::kHold);
      if (now() - hold_start_ >= params().hold_s) finish(Outcome::kSuccess);
    } else {
      set_phase(Phase::kOpen);
    }
  }

  void fill_metrics(TrialResult& r) const override {
    const double target = geometry().aperture_mm;
    // Mean signed error over the last hold_s of the trial (the hold itself when it succeeded).
    double sum = 0.0;
    int n = 0;
    for (auto it = samples_.rbegin(); it != samples_.rend(); ++it) {
      if (it->t < r.end_s - params().hold_s) break;
      sum += it->opening_mm - target;
      ++n;
    }
    r.aperture_error_mm = n > 0 ? sum / n : kNaN;
    r.aperture_overshoot_mm = samples_.empty() ? kNaN : std::max(0.0, peak_ - target);
  }

  struct Sample {
    double t;
    double opening_mm;
  };
  std::vector<Sample> samples_;
  double peak_ = 0.0;
  double hold_start_ = 0.0;
};

}  // namespace

std::unique_ptr<Trial> make_open_to_width_trial(TrialStart start) {
  return std::make_unique<OpenToWidthTrial>(std::move(start));
}

}  // namespace armtrack::train
