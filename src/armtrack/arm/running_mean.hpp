// Per-sample running statistics the arm's watches share (strap slip, free-motion slip, moving
// trunk): an exponential mean over n samples and a count of consecutive samples over a limit.
#pragma once

#include <algorithm>

namespace armtrack::arm {

/// Mean over an exponential window of `n` samples (a = 1/n); starts at `initial`.
class ExpMean {
 public:
  explicit ExpMean(double samples = 1.0, double initial = 0.0)
      : a_(1.0 / std::max(samples, 1.0)), v_(initial) {}
  double add(double x) { return v_ += a_ * (x - v_); }
  double value() const { return v_; }
  void set(double v) { v_ = v; }

 private:
  double a_, v_;
};

/// Counts consecutive samples over a limit; true once `hold` samples in a row were over it.
class HeldExceedance {
 public:
  explicit HeldExceedance(double hold_samples = 1.0) : hold_(hold_samples) {}
  /// `index`: the caller's count of this sample (where the run began: run_start()).
  bool update(bool over, long index = 0) {
    if (over && count_ == 0) start_ = index;
    count_ = over ? count_ + 1 : 0;
    return static_cast<double>(count_) >= hold_;
  }
  void reset() { count_ = 0; }
  /// True while a run over the limit is going on (not yet held long enough, or held).
  bool counting() const { return count_ > 0; }
  long run_start() const { return start_; }

 private:
  double hold_;
  long count_ = 0, start_ = 0;
};

}  // namespace armtrack::arm
