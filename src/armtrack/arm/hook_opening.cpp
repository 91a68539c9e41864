#include "armtrack/arm/hook_opening.hpp"

#include <algorithm>

namespace armtrack::arm {

HookOpening::HookOpening(const HookOpeningParams& params, double rate_hz)
    : p_(params), rate_hz_(rate_hz > 0 && std::isfinite(rate_hz) ? rate_hz : 100.0) {}

void HookOpening::reset() {
  *this = HookOpening(p_, rate_hz_);
}

bool HookOpening::glitch(double x) {
  if (!std::isfinite(x1_)) return false;
  const double predicted = std::isfinite(x2_) ? 2.0 * x1_ - x2_ : x1_;
  const bool beyond_stroke = std::isfinite(zero_) && std::abs(x - zero_) > p_.max_cable_mm;
  if (beyond_stroke || (std::abs(x - predicted) > p_.glitch_mm && glitch_run_ < p_.glitch_samples)) {
    ++glitch_run_;
    return true;
  }
  if (glitch_run_ > 0) {  // a new level after a glitch: no slope or step across it
    x2_ = NAN;
    for (double& h : hist_) h = NAN;
  }
  glitch_run_ = 0;
  return false;
}

void HookOpening::settle(double x) {
  const double pull = dir_ == 0 ? std::abs(filtered_ - zero_) : dir_ * (filtered_ - zero_);
  // "Still" allows for the reading's own noise and quantisation steps, and a noisier reading
  // must stay still longer before a slow movement can be told from it.
  const double span = p_.settle_span_mm + 2.5 * noise_;
  const double seconds = p_.settle_s + noise_ / p_.settle_rate_mm_s;
  // Coming down from a larger opening, the magnet may have settled further off its last rest
  // point (it moves when the hook closes): a wider band, if the reading stays still longer.
  const bool closing = peak_ - pull > p_.closed_band_mm;
  const bool in_band = pull < p_.closed_band_mm || (closing && pull < p_.wide_band_mm);
  const double need = pull < p_.closed_band_mm ? seconds : seconds + p_.wide_settle_s;
  if (in_band) {
    settle_min_ = std::min(settle_min_, x);
    settle_max_ = std::max(settle_max_, x);
    settle_sum_ += x;
    ++settle_n_;
    if (settle_max_ - settle_min_ > span) {
      settle_min_ = settle_max_ = settle_sum_ = x;
      settle_n_ = 1;
    }
    if (settle_n_ >= static_cast<long>(need * rate_hz_)) {
      zero_ = settle_sum_ / static_cast<double>(settle_n_);  // the new rest point
      closed_ = true;
    }
  } else {
    settle_min_ = INFINITY;
    settle_max_ = -INFINITY;
    settle_sum_ = 0.0;
    settle_n_ = 0;
  }
}

double HookOpening::update(double cable_mm) {
  if (!std::isfinite(cable_mm) || glitch(cable_mm)) return open_mm_;
  const double x = cable_mm;
  if (!std::isfinite(zero_)) zero_ = filtered_ = x;  // the session starts with the hook closed
  if (std::isfinite(x2_)) {
    // Clipped so that the fast accelerations of a grasp barely count, loosely enough that the
    // estimate still grows to a large noise within a few time constants.
    // A running mean over the first noise_tau_s, an exponential one after.
    ++noise_n_;
    const double a = std::max(1.0 / static_cast<double>(noise_n_),
                              1.0 - std::exp(-1.0 / (p_.noise_tau_s * rate_hz_)));
    const double d2 = std::abs(x - 2.0 * x1_ + x2_);
    noise_ += a * (std::min({d2, 3.0 * noise_ + 0.05, 1.0}) - noise_);
  }
  // A step: the reading jumped in one sample and stood still for two samples before and after.
  // The hook cannot move so (a movement accelerates over several samples): the magnet slipped
  // on the cable, and the rest point moves with it.
  for (int i = kHistory - 1; i > 0; --i) hist_[i] = hist_[i - 1];
  hist_[0] = x;
  if (std::isfinite(hist_[kHistory - 1])) {
    const double step = hist_[2] - hist_[3];
    const double still = p_.settle_span_mm + noise_;
    bool quiet = std::abs(hist_[0] - hist_[2]) < still && std::abs(hist_[3] - hist_[5]) < still;
    for (int i : {0, 1, 3, 4}) quiet = quiet && std::abs(hist_[i] - hist_[i + 1]) < still;
    // Up to the closed band only: a larger jump is taken for a movement (a simulated hook may
    // jump; a step opening within the band would read closed anyway once it settles).
    if (quiet && std::abs(step) > p_.step_mm + 3.0 * noise_ &&
        std::abs(step) < p_.closed_band_mm) {
      zero_ += step;
      ++steps_;
    }
  }
  x2_ = x1_;
  x1_ = x;
  filtered_ += (1.0 - std::exp(-1.0 / (0.1 * rate_hz_))) * (x - filtered_);
  const double d = x - zero_;
  // The pull direction: an excursion beyond open_detect_mm held for 50 ms (a glitch is shorter)
  // on the side that is not the pull side (unknown yet, or learnt wrong: the hook cannot close
  // that far beyond its rest point).
  const int side = d > p_.open_detect_mm ? 1 : d < -p_.open_detect_mm ? -1 : 0;
  dir_run_ = side != 0 && side != dir_ ? dir_run_ + 1 : 0;
  if (dir_run_ >= std::max(1L, std::lround(0.05 * rate_hz_))) {
    dir_ = side;
    dir_run_ = 0;
  }
  const double pull_now = dir_ == 0 ? std::abs(d) : dir_ * d;
  if (closed_) {
    if (pull_now > p_.settle_span_mm + 1.5 * noise_) {
      closed_ = false;  // opening
    } else {
      // Closed: the rest point follows slow drift; beyond the closed end (the hook cannot close
      // further) the magnet has moved, and the rest point follows faster.
      const double tau = pull_now < -(p_.settle_span_mm + 1.5 * noise_) ? 0.2 : p_.zero_tau_s;
      zero_ += (1.0 - std::exp(-1.0 / (tau * rate_hz_))) * d;
    }
  }
  if (!closed_) {
    peak_ = std::max(peak_, dir_ == 0 ? std::abs(filtered_ - zero_) : dir_ * (filtered_ - zero_));
    settle(x);
    if (closed_) peak_ = 0.0;
  }
  const double pull = dir_ == 0 ? std::abs(x - zero_) : dir_ * (x - zero_);
  open_mm_ = closed_ ? 0.0 : p_.hook_per_cable * std::clamp(pull, 0.0, p_.max_cable_mm);
  return open_mm_;
}

}  // namespace armtrack::arm
