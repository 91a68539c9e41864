#include "armtrack/fusion/mag_delay.hpp"

#include <algorithm>

namespace armtrack::fusion {

void mag_delay_update(const MagDelayParams& p, double ts, double innovation, double wz,
                      MagDelayState& s) {
  // rad: innovations are clipped to this, so a heading jump does not swamp the regression.
  constexpr double kInnovationClip = 0.2;
  // (rad/s)²: the forgotten Σω_z² needed before the estimate is used (enough rotation seen).
  constexpr double kMinSxx = 1.0;
  const double a = 1.0 - ts / p.tau;
  const double y = std::clamp(innovation, -kInnovationClip, kInnovationClip);
  s.sxy = a * s.sxy + wz * (y - s.estimate * wz);
  s.sxx = a * s.sxx + wz * wz;
  if (s.sxx > kMinSxx) s.estimate = std::clamp(-s.sxy / s.sxx, 0.0, p.max);
}

}  // namespace armtrack::fusion
