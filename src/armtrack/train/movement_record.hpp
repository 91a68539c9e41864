// The path of one trial's moving point (hook tip, m; or a joint angle, deg): per-sample speed by
// backward differences and the cumulated path length, for path length ratio, peak speed and SPARC.
#pragma once

#include <vector>

namespace armtrack::train {

class MovementRecord {
 public:
  MovementRecord() { speed_.reserve(4096); }
  void clear() {
    speed_.clear();
    length_ = 0.0;
    first_t_ = last_t_ = 0.0;
  }
  /// One sample at time t that moved the point by `step` (≥ 0) since the previous sample at
  /// `previous_t`. A sample with no time step repeats the previous speed.
  void add(double t, double previous_t, double step) {
    const double dt = t - previous_t;
    const double v = dt > 0.0 ? step / dt : (speed_.empty() ? 0.0 : speed_.back());
    if (speed_.empty()) first_t_ = t;
    last_t_ = t;
    speed_.push_back(v);
    length_ += step;
  }
  double length() const { return length_; }
  double peak_speed() const;
  /// SPARC of the speed profile at its mean sample rate (NaN for fewer than 2 samples).
  double sparc() const;
  const std::vector<double>& speeds() const { return speed_; }

 private:
  std::vector<double> speed_;
  double length_ = 0.0;
  double first_t_ = 0.0;
  double last_t_ = 0.0;
};

}  // namespace armtrack::train
