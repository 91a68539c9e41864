#include "armtrack/arm/strap_slip_monitor.hpp"

#include <cmath>

namespace armtrack::arm {

StrapSlipMonitor::StrapSlipMonitor(const StrapSlipParams& params, double rate_hz)
    : p_(params), rate_hz_(rate_hz) {
  reset();
}

void StrapSlipMonitor::reset() {
  for (std::size_t s = 0; s < 2; ++s) {
    window_[s] = ExpMean(p_.window_s * rate_hz_, 3.0);
    level_[s] = ExpMean(p_.level_s * rate_hz_, 3.0);
    held_[s] = HeldExceedance(p_.hold_s * rate_hz_);
    fast_[s] = ExpMean(p_.onset_window_s * rate_hz_, 3.0);
    fast_over_[s] = false;
    crossings_[s] = 0;
  }
  settle_ = std::lround(p_.settle_s * rate_hz_);
  settle_total_ = static_cast<double>(settle_);
  peak_ = 0;
}

long StrapSlipMonitor::onset(std::size_t s, long run_start) const {
  // The latest up-crossing of the fast mean at or before the slow window's run began.
  long best = run_start;
  const std::size_t n = std::min(crossings_[s], kCrossings);
  for (std::size_t i = 0; i < n; ++i) {
    const long c = crossing_[s][(crossings_[s] - 1 - i) % kCrossings];
    if (c <= run_start) {
      best = c;
      break;
    }
  }
  return best;
}

int StrapSlipMonitor::update(const TwoSegmentEkf::Innovation& nis, bool informative) {
  const long index = samples_++;
  if (!p_.enabled) return -1;
  for (std::size_t s = 0; s < 2; ++s) {
    const bool over = fast_[s].add(std::min(nis.acc[s], p_.nis_clip)) >
                      std::max(p_.factor * level_[s].value(), p_.floor);
    if (over && !fast_over_[s]) crossing_[s][crossings_[s]++ % kCrossings] = index;
    fast_over_[s] = over;
  }
  if (!informative) return -1;
  int slipped = -1;
  double worst = 0.0;
  for (std::size_t s = 0; s < 2; ++s) {
    const double w = window_[s].add(std::min(nis.acc[s], p_.nis_clip));
    const double limit = std::max(p_.factor * level_[s].value(), p_.floor);
    const bool over = w > limit;
    if (settle_ == 0) peak_ = std::max(peak_, w / limit);
    if (!over) level_[s].add(w);
    const bool held = held_[s].update(over && settle_ == 0, index);
    // Both over the limit (an upper-arm slip also moves the elbow the forearm feels): the one
    // further over it slipped.
    if (held && w / limit > worst) {
      worst = w / limit;
      slipped = static_cast<int>(s);
      onset_ = onset(s, held_[s].run_start());
    }
  }
  if (settle_ > 0) --settle_;
  if (slipped < 0) return -1;
  ++slips_;
  for (std::size_t s = 0; s < 2; ++s) {
    held_[s].reset();
    window_[s].set(level_[s].value());
  }
  settle_ = std::lround(p_.settle_s * rate_hz_);
  return slipped;
}

}  // namespace armtrack::arm
