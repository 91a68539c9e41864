#include "armtrack/train/movement_record.hpp"

#include <algorithm>
#include <limits>

#include "armtrack/train/sparc.hpp"

namespace armtrack::train {

double MovementRecord::peak_speed() const {
  if (speed_.empty()) return std::numeric_limits<double>::quiet_NaN();
  return *std::max_element(speed_.begin(), speed_.end());
}

double MovementRecord::sparc() const {
  if (speed_.size() < 2 || !(last_t_ > first_t_)) return std::numeric_limits<double>::quiet_NaN();
  const double rate = static_cast<double>(speed_.size() - 1) / (last_t_ - first_t_);
  return train::sparc(speed_, rate);
}

}  // namespace armtrack::train
